#pragma once
// Linear spring-dashpot normal law (Cundall and Strack 1979; docs/contact-laws.md §linear):
//   F_n = k_n delta - c_n v_n,   c_n = 2 zeta sqrt(k_n m*),
//   zeta = -ln e / sqrt(ln^2 e + pi^2)  (the damping ratio that gives restitution e exactly),
// so a contact lasts t_c = pi / sqrt(k_n/m* - c_n^2/(4 m*^2)) = pi sqrt(m*/k_n) / sqrt(1 - zeta^2)
// whatever the impact speed, and ends with e times the approach speed. The damping may pull at
// the end of unloading, as with hertz (the restitution is exact only then).
// k_n is one stiffness (N/m) for all pairs, a setting of the law; zeta comes per material pair
// from the table's restitution (pair_type, built by make_pair).
// What the later parts read: contact radius a = sqrt(R* delta) (the geometric one), damping
// root sqrt(a m*), friction load k_n delta.
#include <cmath>
#include <limits>
#include <numbers>

#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct linear_spring_dashpot {
  using role = roles::normal;
  struct history {};

  double stiffness = 0.0;  ///< k_n, N/m (> 0)

  /// The law's constants for one material pair: the damping ratio for its restitution.
  struct pair_type {
    double damping_ratio = 0.0;  ///< zeta
  };
  [[nodiscard]] pair_type make_pair(const pair_parameters& materials) const {
    if (!(stiffness > 0.0 && std::isfinite(stiffness)))
      throw parameter_error("linear_spring_dashpot.stiffness", stiffness, "(0, inf) N/m");
    const double log_e = std::log(materials.restitution);
    return {-log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi)};
  }

  [[nodiscard]] TILTH_INLINE double interaction_range(const pair_type&, double, double) const { return 0.0; }

  /// The elastic contact duration pi sqrt(m*/k_n), for the stable time step (damping lengthens
  /// it, by 1/sqrt(1 - zeta^2)); the same at every speed.
  [[nodiscard]] double contact_duration(const pair_type&, double, double effective_mass, double) const {
    return std::numbers::pi * std::sqrt(effective_mass / stiffness);
  }

  TILTH_INLINE normal_result operator()(const contact_kinematics& k, const pair_type& p, history&) const {
    return force(k.effective_radius, k.overlap, k.effective_mass, k.normal_velocity, p, settings_for_lanes());
  }

  /// The same in lane form (the engine's vectorised pair loop).
  using lane_history = lane_vectors<0>;
  struct lane_settings {
    double stiffness;
  };
  [[nodiscard]] lane_settings settings_for_lanes() const { return {stiffness}; }
  TILTH_INLINE normal_result evaluate(const lane_kinematics& k, const pair_type& p, lane_history&,
                                      const lane_settings& s) const {
    return force(k.effective_radius, k.overlap, k.effective_mass, k.normal_velocity, p, s);
  }
  static lane_history to_lanes(const history&) { return {}; }
  static void from_lanes(const lane_history&, history&) {}

 private:
  TILTH_INLINE static normal_result force(double effective_radius, double overlap, double effective_mass,
                                          double normal_velocity, const pair_type& p, const lane_settings& s) {
    const double elastic = s.stiffness * overlap;
    const double damping_root = std::sqrt(s.stiffness * effective_mass);  // sqrt(k_n m*)
    const double damping = -2.0 * p.damping_ratio * damping_root * normal_velocity;
    const double contact_radius = std::sqrt(effective_radius * overlap);
    return {elastic + damping, elastic, contact_radius, std::sqrt(contact_radius * effective_mass), elastic};
  }
};

}  // namespace tilth
