#pragma once
// A rigid clump: member spheres moving as one body (docs/physics.md §5.2). State: centre of mass,
// velocity, orientation quaternion (body -> space), angular momentum L in space; principal
// moments in the body frame. Velocity Verlet on v and L (half kicks), and the orientation
// advanced a full step by LIGGGHTS/LAMMPS' Richardson iteration (second order):
//   q_full = |q + dt/2 w(q) q|, q_half = |q + dt/4 w(q) q|, q_half = |q_half + dt/4 w(q_half) q_half|,
//   q_new = |2 q_half - q_full|,   w(q) = R(q) I^-1 R(q)^T L.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "tilth/clump/orientation_lanes.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth {

struct rigid_body {
  double mass = 0.0, inverse_mass = 0.0;
  vec3 principal_moments = vec3::Zero();  ///< body frame
  vec3 position = vec3::Zero();           ///< centre of mass, space
  vec3 velocity = vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< body -> space
  vec3 angular_momentum = vec3::Zero();                             ///< space
  std::vector<std::uint32_t> members;                               ///< sphere indices (renumbered with sorting)
  std::vector<vec3> offsets;  ///< member centres in the body frame, from the centre of mass

  template <class Archive>
  void checkpoint(Archive& a) {
    a(mass, inverse_mass, principal_moments, position, velocity, orientation, angular_momentum, members, offsets);
  }

  /// The least mass a contact on a member at body-frame offset a can meet along its normal
  /// (docs/physics.md §6). The normal of a contact on a sphere passes through its centre, so
  /// 1/m = 1/M + (a x n)^T I^-1 (a x n) <= 1/M + |a|^2 l_a, l_a the largest eigenvalue of I^-1
  /// in the plane normal to a. A one-sphere clump meets its full mass.
  [[nodiscard]] double contact_mass(const vec3& a) const {
    const double length = a.norm();
    if (!(length > 0.0)) return mass;
    vec3 inverse = vec3::Zero();
    for (int k = 0; k < 3; ++k)
      if (principal_moments[k] > 0.0) inverse[k] = 1.0 / principal_moments[k];
    // Two unit vectors spanning the plane normal to a, and I^-1 restricted to it.
    const vec3 e = a / length;
    const vec3 p = (std::abs(e.x()) < 0.9 ? vec3::UnitX() : vec3::UnitY()).cross(e).normalized(), q = e.cross(p);
    const double pp = p.cwiseProduct(inverse).dot(p), qq = q.cwiseProduct(inverse).dot(q);
    const double pq = p.cwiseProduct(inverse).dot(q);
    const double largest = 0.5 * (pp + qq) + std::sqrt(0.25 * (pp - qq) * (pp - qq) + pq * pq);
    return 1.0 / (inverse_mass + length * length * largest);
  }

  /// I^-1 in the body frame, zero where a principal moment is zero (no rate about that axis).
  [[nodiscard]] vec3 inverse_moments() const {
    vec3 inverse;
    for (int a = 0; a < 3; ++a) inverse[a] = principal_moments[a] > 0.0 ? 1.0 / principal_moments[a] : 0.0;
    return inverse;
  }
  /// w = R I^-1 R^T L for orientation q (clump/orientation_lanes.hpp: the engine's own formula).
  [[nodiscard]] vec3 angular_velocity(const Eigen::Quaterniond& q) const {
    const vec3 inverse = inverse_moments();
    double wx, wy, wz;
    detail::body_rate(q.w(), q.x(), q.y(), q.z(), angular_momentum.x(), angular_momentum.y(), angular_momentum.z(),
                      inverse.x(), inverse.y(), inverse.z(), wx, wy, wz);
    return {wx, wy, wz};
  }
  [[nodiscard]] vec3 angular_velocity() const { return angular_velocity(orientation); }

  /// Implicit rolling resistance over a kick (contact/rolling/constant_torque.hpp): an angular
  /// impulse of `impulse` (h times the members' summed rolling moments, N m s) against the spin;
  /// the spin stops if the impulse can take its angular momentum along the spin axis.
  void resist_rolling(double impulse) {
    if (!(impulse > 0.0)) return;
    const vec3 w = angular_velocity();
    const double speed = w.norm();
    if (!(speed > 0.0)) return;
    const vec3 axis = w / speed;
    if (impulse >= angular_momentum.dot(axis))
      angular_momentum = vec3::Zero();
    else
      angular_momentum -= impulse * axis;
  }

  [[nodiscard]] double kinetic_energy() const {
    return 0.5 * mass * velocity.squaredNorm() + 0.5 * angular_velocity().dot(angular_momentum);
  }

  /// The orientation a full step dt on (clump/orientation_lanes.hpp, the engine's own formula).
  void advance_orientation(double dt) { advance_orientation(dt, inverse_moments()); }
  /// The same with I^-1 given.
  void advance_orientation(double dt, const vec3& inverse) {
    double qw = orientation.w(), qx = orientation.x(), qy = orientation.y(), qz = orientation.z();
    detail::advance_orientation_lane(qw, qx, qy, qz, angular_momentum.x(), angular_momentum.y(), angular_momentum.z(),
                                     inverse.x(), inverse.y(), inverse.z(), dt);
    orientation = Eigen::Quaterniond(qw, qx, qy, qz);
  }
};

}  // namespace tilth
