#pragma once
// An analytic cylindrical wall about an axis: spheres inside it (a tube, a soil bin) or
// outside it (a roller, a shaft). Finite length: contacts only where the centre's axial
// coordinate lies within [0, length] from `base` (no end caps; add planes for those).
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/vec3.hpp"
#include "tilth/geometry/surface_contact.hpp"

namespace tilth {

struct cylinder_wall {
  vec3 base = vec3::Zero();                                 ///< a point on the axis
  vec3 axis = vec3::UnitZ();                                ///< unit
  double radius = 0.0;                                      ///< m
  double length = std::numeric_limits<double>::infinity();  ///< along the axis from base
  bool inside = true;                                       ///< spheres inside the cylinder (else outside)

  void validate() const {
    check::finite("cylinder.base", base);
    check::finite("cylinder.axis", axis);
    if (std::abs(axis.norm() - 1.0) > 1e-9)
      throw parameter_error("cylinder.axis length", axis.norm(), "1 (a unit vector)");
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

  // The Surface concept (geometry/surface.hpp).
  /// Its bounding box; all infinite for an infinite length (the engine clips it to the domain).
  [[nodiscard]] std::pair<vec3, vec3> bounds() const {
    if (std::isinf(length))
      return {vec3::Constant(-std::numeric_limits<double>::infinity()),
              vec3::Constant(std::numeric_limits<double>::infinity())};
    const vec3 end = base + length * axis, r = vec3::Constant(radius);
    return {base.cwiseMin(end) - r, base.cwiseMax(end) + r};
  }
  /// Whether a sphere centre at x is within `reach` of the wall, counting the open ends as if the
  /// wall went on by `reach` (a centre just beyond an end can move inside): the engine keeps only
  /// such spheres as candidates, not every sphere in the bounding box.
  [[nodiscard]] bool near(const vec3& x, double reach) const {
    const vec3 d = x - base;
    const double along = d.dot(axis);
    if (along < -reach || along > length + reach) return false;
    return std::abs((d - along * axis).norm() - radius) < reach;
  }
  /// Appends the contact of a sphere centre within reach (gap in (0, reach)): one, on the face.
  void contacts(const vec3& centre, double reach, std::vector<mesh_contact>& out) const {
    double gap = 0.0;
    vec3 n;
    if (distance(centre, gap, n) && gap < reach && gap > 0.0)
      out.push_back({centre - gap * n, n, gap, 0u, mesh_region::face});
  }
  /// Turns the cylinder by `rotation` about `centre`, then shifts it.
  template <class Archive>
  void checkpoint(Archive& a) {
    a(base, axis, radius, length, inside);
  }

  void transform(const Eigen::Matrix3d& rotation, const vec3& centre, const vec3& shift) {
    base = centre + rotation * (base - centre) + shift;
    axis = (rotation * axis).normalized();
  }
};

}  // namespace tilth
