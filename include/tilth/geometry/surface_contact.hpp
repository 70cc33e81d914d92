#pragma once
// What a surface reports of a sphere within its reach (geometry/surface.hpp): one contact per
// feature touched, with the feature's id so that the engine can keep each contact's history.
#include <cstdint>

#include "tilth/core/vec3.hpp"

namespace tilth {

enum class mesh_region : std::uint8_t { face, edge, vertex };

struct mesh_contact {
  vec3 point;             ///< closest point on the surface
  vec3 normal;            ///< unit, from the surface to the sphere centre
  double distance;        ///< centre to the closest point
  std::uint32_t feature;  ///< feature id (a mesh: faces, then edges, then vertices; a cylinder: 0)
  mesh_region region;
};

}  // namespace tilth
