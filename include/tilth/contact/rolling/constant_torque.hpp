#pragma once
// EDEM "Standard" (type A) rolling friction, a constant directional torque (physics.md §2.1):
//   tau_i = -mu_r F_n R_i w_i/|w_i|, applied to each sphere with its own lever arm
//   (centre to contact point, R_i - delta/2) and its own angular velocity, not the relative
//   one (LIGGGHTS cdt uses R* and w_i - w_j: about half the torque for equal spheres).
// F_n is the elastic normal force (EDEM does not say; the elastic part cannot go negative);
// with JKR, the law's friction_normal_force.
// Optional anti-reversal limiter (physics.md §2.5): |tau| <= I |w| / dt, so the torque alone
// cannot reverse the spin within one step (damps the chatter of a sphere at rest). Off by
// default for EDEM parity; type A only.
//
// `form = liggghts_cdt` gives LIGGGHTS' `rolling_friction cdt` instead (physics.md §2.2):
// tau = mu_r F_el R* w_rel/|w_rel| with w_rel = w_i - w_j less its component along n, -tau on
// i and +tau on j - about half the type A torque for equal spheres. For parity runs against
// LIGGGHTS decks; EDEM calibrations need type A.
#include <cmath>

#include "tilth/contact/roles.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct constant_torque {
  using role = roles::rolling;
  struct history {};

  enum class convention { edem_type_a, liggghts_cdt };
  convention form = convention::edem_type_a;
  bool anti_reversal_limiter = false;

  /// The engine fills contact_kinematics::spin_axis_i/j (w/|w| per sphere, once a step).
  static constexpr bool needs_spin_axis = true;
  /// The LIGGGHTS form reads the relative spin instead: the engine may skip the axes.
  [[nodiscard]] bool reads_spin_axis() const noexcept { return form == convention::edem_type_a; }

  TILTH_INLINE rolling_torques operator()(const contact_kinematics& k, const pair_parameters& p,
                                          const normal_result& n, history&) const {
    const double magnitude_per_lever = p.rolling_friction * std::max(n.friction_normal_force, 0.0);
    if (form == convention::liggghts_cdt) {
      vec3 relative = k.angular_velocity_i - k.angular_velocity_j;
      relative -= relative.dot(k.normal) * k.normal;  // no torsion (torsionTorque off)
      const double spin = relative.norm();
      if (!(spin > 0.0)) return {};
      const vec3 tau = (magnitude_per_lever * k.effective_radius / spin) * relative;
      return {-tau, tau};
    }
    return {torque(k.angular_velocity_i, k.spin_axis_i, magnitude_per_lever * k.lever_i, k.moment_of_inertia_i, k.time_step),
            torque(k.angular_velocity_j, k.spin_axis_j, magnitude_per_lever * k.lever_j, k.moment_of_inertia_j, k.time_step)};
  }

 private:
  [[nodiscard]] TILTH_INLINE vec3 torque(const vec3& omega, const vec3& axis, double magnitude, double inertia,
                                         double dt) const {
    if (anti_reversal_limiter) magnitude = std::min(magnitude, inertia * omega.dot(axis) / dt);
    return -magnitude * axis;
  }
};

}  // namespace tilth
