#pragma once
// An analytic cylindrical wall about an axis: spheres inside it (a tube, a soil bin) or
// outside it (a roller, a shaft). Finite length: contacts only where the centre's axial
// coordinate lies within [0, length] from `base` (no end caps; add planes for those).
#include <cmath>
#include <limits>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth {

struct cylinder_wall {
  vec3 base = vec3::Zero();     ///< a point on the axis
  vec3 axis = vec3::UnitZ();    ///< unit
  double radius = 0.0;          ///< m
  double length = std::numeric_limits<double>::infinity();  ///< along the axis from base
  bool inside = true;           ///< spheres inside the cylinder (else outside)

  void validate() const {
    check::finite("cylinder.base", base);
    check::finite("cylinder.axis", axis);
    if (std::abs(axis.norm() - 1.0) > 1e-9) throw parameter_error("cylinder.axis length", axis.norm(), "1 (a unit vector)");
    check::positive("cylinder.radius", radius);
    check::positive("cylinder.length", length);
  }

  /// Gap from the wall surface to the sphere centre (>= 0 on the sphere side) and the normal
  /// from the wall to the centre; false when the centre is outside the axial range or on the axis.
  [[nodiscard]] bool distance(const vec3& centre, double& gap, vec3& normal) const {
    const vec3 d = centre - base;
    const double along = d.dot(axis);
    if (along < 0.0 || along > length) return false;
    const vec3 radial = d - along * axis;
    const double rho = radial.norm();
    if (!(rho > 0.0)) return false;
    const vec3 out = radial / rho;
    gap = inside ? radius - rho : rho - radius;
    normal = inside ? vec3(-out) : out;
    return true;
  }
};

}  // namespace tilth
