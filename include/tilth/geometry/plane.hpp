#pragma once
// An infinite plane wall. Spheres on the side its normal points to touch it; a sphere whose
// centre is behind the plane does not (a box of planes then never pushes across a corner).
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth {

struct plane {
  vec3 point = vec3::Zero();
  vec3 normal = vec3::UnitZ();  ///< unit, pointing into the region the spheres occupy
  material_id material = 0;
  vec3 velocity = vec3::Zero();  ///< prescribed translation (m/s)

  /// A plane through `point` with the given (not necessarily unit) normal.
  static plane through(const vec3& point, const vec3& normal, material_id material,
                       const vec3& velocity = vec3::Zero()) {
    check::finite("plane.point", point);
    check::finite("plane.normal", normal);
    check::finite("plane.velocity", velocity);
    const double length = normal.norm();
    if (!(length > 0.0)) throw parameter_error("plane.normal length", length, "(0, inf)");
    return plane{point, normal / length, material, velocity};
  }

  [[nodiscard]] double signed_distance(const vec3& x) const { return (x - point).dot(normal); }

  template <class Archive>
  void checkpoint(Archive& a) {
    a(point, normal, material, velocity);
  }
};

}  // namespace tilth
