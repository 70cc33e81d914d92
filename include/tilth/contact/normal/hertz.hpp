#pragma once
// Hertz normal force with EDEM's restitution damping (docs/physics.md §1.2):
//   S_n = 2 E* sqrt(R* delta),  F_el = (4/3) E* sqrt(R*) delta^{3/2} = (2/3) S_n delta,
//   F_d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n.
// By default the damping may pull during the end of unloading (the "attractive tail"), which
// is what reproduces the input restitution exactly; `tension::clamped` forbids F_n < 0, as
// LIGGGHTS' limitForce does (the restitution is then higher than the input, docs/physics.md §1.2).
#include <algorithm>
#include <cmath>
#include <limits>

#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/integrate/time_step.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct hertz {
  using role = roles::normal;
  struct history {};
  enum class tension { kept, clamped };

  tension damping_tension = tension::kept;

  /// Extra reach beyond touching at which the law acts, for spheres of radii r_i, r_j
  /// (r_j = +inf for a wall): none for Hertz.
  [[nodiscard]] TILTH_INLINE double interaction_range(const pair_parameters&, double /*radius_i*/,
                                                      double /*radius_j*/) const {
    return 0.0;
  }

  /// Elastic contact duration of a head-on impact at impact_speed (docs/physics.md §6), for
  /// the stable time step; +inf at rest (Hertz pulls nothing together).
  [[nodiscard]] double contact_duration(const pair_parameters& p, double effective_radius, double effective_mass,
                                        double impact_speed) const {
    if (!(impact_speed > 0.0)) return std::numeric_limits<double>::infinity();
    return hertz_contact_time(effective_mass, effective_radius, p.effective_youngs_modulus, impact_speed);
  }

  TILTH_INLINE normal_result operator()(const contact_kinematics& k, const pair_parameters& p, history&) const {
    return force(k.effective_radius, k.overlap, k.effective_mass, k.normal_velocity, p, settings_for_lanes());
  }

  /// The same in lane form (the engine's vectorised pair loop), the settings as numbers.
  using lane_history = lane_vectors<0>;
  struct lane_settings {
    double tension_floor;  ///< 0 clamped, -inf kept
  };
  [[nodiscard]] lane_settings settings_for_lanes() const {
    return {offset_unless_off(damping_tension == tension::clamped)};
  }
  TILTH_INLINE normal_result evaluate(const lane_kinematics& k, const pair_parameters& p, lane_history&,
                                      const lane_settings& s) const {
    return force(k.effective_radius, k.overlap, k.effective_mass, k.normal_velocity, p, s);
  }
  static lane_history to_lanes(const history&) { return {}; }
  static void from_lanes(const lane_history&, history&) {}

 private:
  TILTH_INLINE static normal_result force(double effective_radius, double overlap, double effective_mass,
                                          double normal_velocity, const pair_parameters& p, const lane_settings& s) {
    const double contact_radius = std::sqrt(effective_radius * overlap);
    const double elastic = (4.0 / 3.0) * p.effective_youngs_modulus * contact_radius * overlap;
    // -2 sqrt(5/6) beta sqrt(S_n m*) v_n with sqrt(S_n m*) = sqrt(2 E*) sqrt(a m*).
    const double damping_root = std::sqrt(contact_radius * effective_mass);
    const double damping = -p.normal_damping_per_root * damping_root * normal_velocity;
    // max(total, 0) clamped, the total kept otherwise (see offset_unless_off).
    return {std::max(elastic + damping, s.tension_floor), elastic, contact_radius, damping_root, elastic};
  }
};

}  // namespace tilth
