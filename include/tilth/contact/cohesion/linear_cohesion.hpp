#pragma once
// Linear cohesion, an adjusting part of contact_model (role roles::cohesion, declared here:
// contact_model composes any role it does not know as a part that adjusts the normal result).
// The attraction of EDEM's "Linear Cohesion" model (EDEM Theory Reference Guide; LIGGGHTS'
// `cohesion sjkr` is the same force on a different area, docs/contact-laws.md §cohesion):
//   F_c = k_c A,  A = pi a^2,
// k_c the cohesion energy density (J/m^3), a the normal law's contact radius (Hertz and the
// linear law: a^2 = R* delta, so F_c = pi k_c R* delta). It acts only in contact, along -n
// (it pulls the spheres together), and is added to the total normal force; the friction load
// stays the normal law's repulsive force (as the JKR part's default cap, docs/physics.md §3.2).
// With Hertz the force F = (4/3) E* sqrt(R*) delta^{3/2} - pi k_c R* delta is zero at
// delta_0 = (3 pi k_c / (4 E*))^2 R*, where a pair at rest settles.
#include <cmath>
#include <numbers>

#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

namespace roles {
struct cohesion {};
}  // namespace roles

struct linear_cohesion {
  using role = roles::cohesion;
  struct history {};

  double energy_density = 0.0;  ///< k_c, J/m^3 (>= 0)

  /// Per material pair: k_c, checked (one value for all pairs today; the slot is where a
  /// per-pair value from the material table would go).
  struct pair_type {
    double energy_density = 0.0;
  };
  [[nodiscard]] pair_type make_pair(const pair_parameters&) const {
    if (!(energy_density >= 0.0 && std::isfinite(energy_density)))
      throw parameter_error("linear_cohesion.energy_density", energy_density, "[0, inf) J/m^3");
    return {energy_density};
  }

  TILTH_INLINE void operator()(const contact_kinematics&, const pair_type& p, normal_result& n, history&) const {
    n.force -= pull(n, p.energy_density);
  }

  using lane_history = lane_vectors<0>;
  static lane_history to_lanes(const history&) { return {}; }
  static void from_lanes(const lane_history&, history&) {}
  struct lane_settings {};
  [[nodiscard]] lane_settings settings_for_lanes() const { return {}; }
  TILTH_INLINE static void evaluate(const lane_kinematics&, const pair_type& p, normal_result& n, lane_history&,
                                    const lane_settings&) {
    n.force -= pull(n, p.energy_density);
  }

 private:
  TILTH_INLINE static double pull(const normal_result& n, double energy_density) {
    return energy_density * std::numbers::pi * n.contact_radius * n.contact_radius;
  }
};

}  // namespace tilth
