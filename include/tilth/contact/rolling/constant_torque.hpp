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
#include <algorithm>
#include <cmath>
#include <limits>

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
    lane_history none;
    const lane_torques t = evaluate(tilth::to_lanes(k), p, n, none, settings_for_lanes());
    return {to_vec3(t.on_i), to_vec3(t.on_j)};
  }

  /// The law in lane form (the engine's vectorised pair loop; operator() converts to it), the
  /// settings as numbers: both forms are computed and the form's weight picks one.
  using lane_history = lane_vectors<0>;
  static lane_history to_lanes(const history&) { return {}; }
  static void from_lanes(const lane_history&, history&) {}
  struct lane_settings {
    double cdt_weight;      ///< 1 for liggghts_cdt, 0 for type A
    double limiter_offset;  ///< 0 with the anti-reversal limiter, +inf without
  };
  [[nodiscard]] lane_settings settings_for_lanes() const {
    return {weight_of(form == convention::liggghts_cdt), -offset_unless_off(anti_reversal_limiter)};
  }

  TILTH_INLINE static lane_torques evaluate(const lane_kinematics& k, const pair_parameters& p, const normal_result& n,
                                            lane_history&, const lane_settings& s) {
    const double magnitude_per_lever = p.rolling_friction * std::max(n.friction_normal_force, 0.0);
    // LIGGGHTS cdt: the relative spin less its component along n (torsionTorque off); no spin,
    // no torque.
    lane_vec3 relative = k.angular_velocity_i - k.angular_velocity_j;
    relative = relative - dot(relative, k.normal) * k.normal;
    const double spin = std::sqrt(squared_norm(relative));
    const lane_vec3 tau = (spin > 0.0 ? magnitude_per_lever * k.effective_radius / spin : 0.0) * relative;
    // Type A: each sphere's own axis and lever.
    const lane_vec3 on_i = torque(k.angular_velocity_i, k.spin_axis_i, magnitude_per_lever * k.lever_i,
                                  k.moment_of_inertia_i, k.time_step, s.limiter_offset);
    const lane_vec3 on_j = torque(k.angular_velocity_j, k.spin_axis_j, magnitude_per_lever * k.lever_j,
                                  k.moment_of_inertia_j, k.time_step, s.limiter_offset);
    return {blend(s.cdt_weight, -tau, on_i), blend(s.cdt_weight, tau, on_j)};
  }

 private:
  /// -min(magnitude, I |w| / dt) axis with the limiter (offset 0), -magnitude axis without (+inf).
  [[nodiscard]] TILTH_INLINE static lane_vec3 torque(const lane_vec3& omega, const lane_vec3& axis, double magnitude,
                                                     double inertia, double dt, double limiter_offset) {
    return -std::min(magnitude, inertia * dot(omega, axis) * (1.0 / dt) + limiter_offset) * axis;  // 1/dt: once a loop
  }
};

}  // namespace tilth
