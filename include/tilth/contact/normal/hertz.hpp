#pragma once
// Hertz normal force with EDEM's restitution damping (physics.md §1.2):
//   S_n = 2 E* sqrt(R* delta),  F_el = (4/3) E* sqrt(R*) delta^{3/2} = (2/3) S_n delta,
//   F_d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n.
// By default the damping may pull during the end of unloading (the "attractive tail"), which
// is what reproduces the input restitution exactly; `tension::clamped` forbids F_n < 0, as
// LIGGGHTS' limitForce does (the restitution is then higher than the input, physics.md §1.2).
#include <algorithm>
#include <cmath>

#include "tilth/contact/roles.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct hertz {
  using role = roles::normal;
  struct history {};
  enum class tension { kept, clamped };

  tension damping_tension = tension::kept;

  /// Extra reach beyond touching at which the law acts, for spheres of radii r_i, r_j
  /// (r_j = +inf for a wall): none for Hertz.
  [[nodiscard]] TILTH_INLINE double interaction_range(const pair_parameters&, double /*radius_i*/, double /*radius_j*/) const {
    return 0.0;
  }

  TILTH_INLINE normal_result operator()(const contact_kinematics& k, const pair_parameters& p, history&) const {
    const double contact_radius = std::sqrt(k.effective_radius * k.overlap);
    const double elastic = (4.0 / 3.0) * p.effective_youngs_modulus * contact_radius * k.overlap;
    // -2 sqrt(5/6) beta sqrt(S_n m*) v_n with sqrt(S_n m*) = sqrt(2 E*) sqrt(a m*).
    const double damping_root = std::sqrt(contact_radius * k.effective_mass);
    const double damping = -p.normal_damping_per_root * damping_root * k.normal_velocity;
    double total = elastic + damping;
    if (damping_tension == tension::clamped) total = std::max(total, 0.0);
    return {total, elastic, contact_radius, damping_root, elastic};
  }
};

}  // namespace tilth
