#pragma once
// What the straw-on-soil scene of the contact-calibration tests is made of (the scene itself:
// scenario/straw_soil_rig.hpp; docs/contact-calibration.md §6): the straw, the soil, the
// straw-soil coefficients and the bin's floor profile. A header without the engine, so that
// code that only describes a run does not compile a simulation.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/soil/soil_model.hpp"
#include "tilth/straw/straw_segment.hpp"

namespace tilth {

enum class straw_body_kind { bonded, rigid };

/// Straw-soil contact coefficients (the calibrated quantities).
struct straw_soil_contact {
  double restitution = 0.2;
  double static_friction = 0.4;
  double rolling_friction = 0.0;
  double surface_energy = 0.0;  ///< J/m^2; the study gives none

  void validate(const std::string& what) const {
    check::in_left_open(what + " restitution", restitution, 0.0, 1.0);
    check::non_negative(what + " static friction", static_friction);
    check::non_negative(what + " rolling friction", rolling_friction);
    check::non_negative(what + " surface energy", surface_energy);
  }
};

/// One pair's coefficients in a table.
inline void set_pair_coefficients(material_table& t, material_id a, material_id b, double restitution,
                                  double static_friction, double rolling_friction, double surface_energy) {
  interaction v;
  v.restitution = restitution;
  v.static_friction = static_friction;
  v.rolling_friction = rolling_friction;
  v.surface_energy = surface_energy;
  t.set_pair(a, b, v);
}

/// The straw's pairs in a table that also holds the soil and the steel: the straw's own pairs as
/// the compression test has them (no rolling friction between its spheres: the bonds carry it),
/// the straw on steel from the study's Table 1, skin-soil and pulp-soil from the straw-soil
/// contact (pulp-soil the skin's unless given). Shared by every scene with straw and soil.
inline void set_straw_pairs(material_table& t, material_id skin, material_id pulp, material_id soil, material_id steel,
                            const straw_material_parameters& sm, const straw_soil_contact& skin_soil,
                            const std::optional<straw_soil_contact>& pulp_soil) {
  const auto pair = [&](material_id a, material_id b, double e, double mu, double mu_r, double gamma) {
    set_pair_coefficients(t, a, b, e, mu, mu_r, gamma);
  };
  pair(skin, skin, sm.skin_skin.restitution, sm.skin_skin.static_friction, 0.0, 0.0);
  pair(skin, pulp, sm.skin_pulp.restitution, sm.skin_pulp.static_friction, 0.0, 0.0);
  pair(pulp, pulp, sm.pulp_pulp.restitution, sm.pulp_pulp.static_friction, 0.0, 0.0);
  pair(skin, steel, sm.skin_steel.restitution, sm.skin_steel.static_friction, sm.skin_steel.rolling_friction, 0.0);
  pair(pulp, steel, sm.pulp_steel.restitution, sm.pulp_steel.static_friction, sm.pulp_steel.rolling_friction, 0.0);
  const straw_soil_contact& ps = pulp_soil ? *pulp_soil : skin_soil;
  pair(skin, soil, skin_soil.restitution, skin_soil.static_friction, skin_soil.rolling_friction,
       skin_soil.surface_energy);
  pair(pulp, soil, ps.restitution, ps.static_friction, ps.rolling_friction, ps.surface_energy);
}

/// A point of the bed's floor profile, in the x-z plane.
struct profile_point {
  double x = 0.0, z = 0.0;
};

struct straw_soil_setup {
  straw_geometry straw;
  straw_bond_parameters straw_bonds;
  straw_material_parameters straw_materials;
  straw_body_kind straw_body = straw_body_kind::bonded;
  soil_parameters soil;
  soil_particle_parameters soil_particles;
  straw_soil_contact skin_soil;
  std::optional<straw_soil_contact> pulp_soil;                  ///< none: the skin-soil values
  std::vector<profile_point> floor{{-0.03, 0.0}, {0.03, 0.0}};  ///< increasing x, at least two points
  double width = 0.035;                                         ///< m, the bin across (y)
  double bed_depth = 6e-3;  ///< m of soil, from its particles' volume at the solid fraction below
  double bed_solid_fraction = 0.5;
  double wall_height = 0.03;        ///< m above the floor's highest point
  double time_step_fraction = 0.1;  ///< of the soil's stable limit (its JKR contacts settle at a tenth)
  /// The bonds' step: their stiffest natural period over this (the straw compression's converged
  /// resolution, docs/straw-model.md); the step is the smaller of the two.
  double steps_per_bond_period = 40.0;
  double rest_speed = 5e-3;      ///< m/s rms: the bed is at rest
  double max_settle_time = 1.0;  ///< s
  double runaway_speed = 10.0;   ///< m/s: a faster sphere stops the run with a diagnosis
  int threads = 1;
  std::uint64_t seed = 1;  ///< of the bed (the straw's own layout has straw.seed)

  void validate() const {
    straw.validate();
    soil.validate();
    soil_particles.validate();
    skin_soil.validate("skin-soil");
    if (pulp_soil) pulp_soil->validate("pulp-soil");
    if (floor.size() < 2) throw parameter_error("floor profile points", floor.size(), "at least 2");
    for (std::size_t k = 0; k < floor.size(); ++k) {
      if (!std::isfinite(floor[k].x) || !std::isfinite(floor[k].z))
        throw parameter_error("floor profile point " + std::to_string(k), "not finite", "finite x and z");
      if (k > 0 && !(floor[k].x > floor[k - 1].x))
        throw parameter_error("floor profile x", floor[k].x, "increasing along the profile");
    }
    check::positive("bin width", width);
    check::positive("bed depth", bed_depth);
    if (!(bed_solid_fraction > 0.1 && bed_solid_fraction < 0.7))
      throw parameter_error("bed solid fraction", bed_solid_fraction, "(0.1, 0.7)");
    check::positive("wall height", wall_height);
    if (!(time_step_fraction > 0.0 && time_step_fraction <= 1.0))
      throw parameter_error("time step fraction", time_step_fraction, "(0, 1]");
    if (!(steps_per_bond_period >= 10.0 && steps_per_bond_period <= 1e4))
      throw parameter_error("steps per bond period", steps_per_bond_period, "[10, 1e4]");
    check::positive("rest speed", rest_speed);
    check::positive("max settle time", max_settle_time);
    check::positive("runaway speed", runaway_speed);
    if (threads < 1) throw parameter_error("threads", threads, "[1, inf)");
    const double particle = 2.0 * soil_particle_maker(soil_particles, soil.density).largest_reach();
    if (!(width >= 3.0 * particle))
      throw parameter_error(
          "bin width", width,
          "[" + detail::format_number(3.0 * particle) + ", inf) m: at least 3 of the largest soil particles");
  }
};

/// The floor's height at x (linear between the profile's points, flat beyond its ends).
inline double floor_height(const std::vector<profile_point>& f, double x) {
  if (x <= f.front().x) return f.front().z;
  for (std::size_t k = 1; k < f.size(); ++k)
    if (x <= f[k].x) return f[k - 1].z + (x - f[k - 1].x) / (f[k].x - f[k - 1].x) * (f[k].z - f[k - 1].z);
  return f.back().z;
}

}  // namespace tilth
