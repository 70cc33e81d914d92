#pragma once
// The six planes of an axis-aligned box, normals pointing inwards; faces can be left open.
#include <vector>

#include "tilth/core/parameter_checks.hpp"
#include "tilth/geometry/plane.hpp"

namespace tilth {

struct box_faces {
  bool x_low = true, x_high = true, y_low = true, y_high = true, z_low = true, z_high = true;
};

inline std::vector<plane> box_walls(const vec3& lower, const vec3& upper, material_id material, box_faces faces = {}) {
  for (int d = 0; d < 3; ++d)
    if (!(upper[d] > lower[d])) throw parameter_error("box upper - lower", upper[d] - lower[d], "(0, inf)");
  std::vector<plane> walls;
  if (faces.x_low) walls.push_back(plane::through(lower, vec3::UnitX(), material));
  if (faces.x_high) walls.push_back(plane::through(upper, -vec3::UnitX(), material));
  if (faces.y_low) walls.push_back(plane::through(lower, vec3::UnitY(), material));
  if (faces.y_high) walls.push_back(plane::through(upper, -vec3::UnitY(), material));
  if (faces.z_low) walls.push_back(plane::through(lower, vec3::UnitZ(), material));
  if (faces.z_high) walls.push_back(plane::through(upper, -vec3::UnitZ(), material));
  return walls;
}

}  // namespace tilth
