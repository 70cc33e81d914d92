#pragma once
// A flat ring (annulus) wall: the plane through `centre` with normal `axis`, between
// inner_radius and outer_radius from the axis; two-sided. The closest point of the ring to a
// sphere centre is on the face (feature 0), on the inner edge circle (1) or on the outer edge
// circle (2), so each sphere has at most one contact with it. The faces where the two boxes of a
// direct shear ring part are annuli: without them a grain that the lower box carries past the
// upper box's wall meets only the cylinder's open end (soil/soil_shear.hpp).
#include <algorithm>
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

struct annulus_wall {
  vec3 centre = vec3::Zero();  ///< on the axis, in the plane
  vec3 axis = vec3::UnitZ();   ///< unit normal of the plane
  double inner_radius = 0.0;   ///< m (0: a disc)
  double outer_radius = 0.0;   ///< m

  void validate() const {
    check::finite("annulus.centre", centre);
    check::finite("annulus.axis", axis);
    if (std::abs(axis.norm() - 1.0) > 1e-9)
      throw parameter_error("annulus.axis length", axis.norm(), "1 (a unit vector)");
    check::non_negative("annulus.inner_radius", inner_radius);
    if (!(outer_radius > inner_radius && std::isfinite(outer_radius)))
      throw parameter_error("annulus.outer_radius", outer_radius,
                            "(" + detail::format_number(inner_radius) + ", inf) m: beyond the inner radius");
  }

  /// The closest point of the ring to x and its feature; false on the axis of a ring with a hole
  /// (every point of the inner edge is equally close: no single contact).
  [[nodiscard]] bool closest(const vec3& x, vec3& point, std::uint32_t& feature, mesh_region& region) const {
    const vec3 d = x - centre;
    const vec3 radial = d - d.dot(axis) * axis;
    const double rho = radial.norm();
    if (rho >= inner_radius && rho <= outer_radius) {
      point = centre + radial;
      feature = 0;
      region = mesh_region::face;
      return true;
    }
    if (!(rho > 0.0)) return false;  // inner_radius > 0 here
    const bool inner = rho < inner_radius;
    point = centre + (inner ? inner_radius : outer_radius) / rho * radial;
    feature = inner ? 1u : 2u;
    region = mesh_region::edge;
    return true;
  }

  /// Whether a sphere centre at x is within `reach` of the ring (the engine's candidates).
  [[nodiscard]] bool near(const vec3& x, double reach) const {
    const vec3 d = x - centre;
    const double height = d.dot(axis);
    if (std::abs(height) >= reach) return false;
    const double rho = (d - height * axis).norm();
    const double beyond = rho < inner_radius ? inner_radius - rho : rho > outer_radius ? rho - outer_radius : 0.0;
    return beyond * beyond + height * height < reach * reach;
  }

  // The Surface concept (geometry/surface.hpp).
  [[nodiscard]] std::pair<vec3, vec3> bounds() const {
    // A disc of radius R with unit normal n reaches R sqrt(1 - n_k^2) along coordinate k.
    const vec3 half = outer_radius * (vec3::Ones() - axis.cwiseProduct(axis)).cwiseMax(0.0).cwiseSqrt();
    return {centre - half, centre + half};
  }
  /// Appends the contact of a sphere centre whose distance to the ring lies in (0, reach).
  void contacts(const vec3& x, double reach, std::vector<mesh_contact>& out) const {
    vec3 q;
    std::uint32_t feature = 0;
    mesh_region region = mesh_region::face;
    if (!closest(x, q, feature, region)) return;
    const vec3 d = x - q;
    const double distance = d.norm();
    if (distance > 0.0 && distance < reach) out.push_back({q, d / distance, distance, feature, region});
  }
  /// Turns the ring by `rotation` about `pivot`, then shifts it.
  template <class Archive>
  void checkpoint(Archive& a) {
    a(centre, axis, inner_radius, outer_radius);
  }

  void transform(const Eigen::Matrix3d& rotation, const vec3& pivot, const vec3& shift) {
    centre = pivot + rotation * (centre - pivot) + shift;
    axis = (rotation * axis).normalized();
  }
};

}  // namespace tilth
