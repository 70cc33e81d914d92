#pragma once
// Two spheres through the full engine, for any contact law: the test helper of the law sweep
// and the linear-law validation. Equal spheres of `grain_material` (radius 1 mm, 2500 kg/m^3,
// E = 10 MPa, nu = 0.3), no gravity, brute-force pairs, the step a fraction of the law's own
// contact duration at the impact speed (contact/law_traits.hpp).
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "tilth/contact/law_traits.hpp"
#include "tilth/material/material_table.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/simulation.hpp"

namespace tilth_test {

inline constexpr double grain_radius = 1e-3, grain_density = 2500.0, grain_youngs = 1e7, grain_poisson = 0.3;

inline double grain_mass() { return grain_density * 4.0 / 3.0 * std::numbers::pi * std::pow(grain_radius, 3); }

struct body_state {
  tilth::vec3 position = tilth::vec3::Zero();
  tilth::vec3 velocity = tilth::vec3::Zero();
  tilth::vec3 spin = tilth::vec3::Zero();
};

struct impact_outcome {
  body_state a, b;
  double contact_duration = 0.0;  ///< s, while the spheres overlap (crossings interpolated between steps)
  double kinetic_energy_before = 0.0, kinetic_energy_after = 0.0;
  std::uint64_t contact_steps = 0;
};

/// One material "grain" with the given interaction; returns the table.
inline tilth::material_table grain_table(double restitution, double friction, double rolling_friction,
                                         double surface_energy = 0.0, double rolling_damping_ratio = 0.0) {
  tilth::material_table materials;
  materials.add(tilth::material::from_youngs_modulus("grain", grain_density, grain_youngs, grain_poisson));
  materials.set_default_interaction(restitution, friction, rolling_friction);
  materials.set_default_cohesion(surface_energy, rolling_damping_ratio);
  return materials;
}

template <class Law>
using pair_sim = tilth::simulation<Law, tilth::no_bonds, tilth::velocity_verlet, tilth::brute_force>;

template <class Law>
pair_sim<Law> make_pair_sim(const Law& law, const tilth::material_table& materials, double time_step) {
  tilth::simulation_settings settings;
  settings.time_step = time_step;
  settings.gravity = tilth::vec3::Zero();
  settings.domain_lower = tilth::vec3::Constant(-0.05);
  settings.domain_upper = tilth::vec3::Constant(0.05);
  return pair_sim<Law>(materials, settings, law);
}

/// The law's step for an impact at `speed`: its contact duration over `steps_per_contact`.
template <class Law>
double step_for(const Law& law, const tilth::material_table& materials, double speed, double steps_per_contact) {
  const auto pair = tilth::make_law_pair(law, materials.resolve(0, 0));
  const double duration = tilth::contact_duration_of(law, pair, 0.5 * grain_radius, 0.5 * grain_mass(), speed);
  if (!std::isfinite(duration)) throw std::logic_error("step_for: the law gives no contact duration");
  return duration / steps_per_contact;
}

template <class Sim>
double kinetic_energy(const Sim& sim) {
  return sim.kinetic_energy();
}

/// a hits b; runs until the pair is out of the law's reach again.
template <class Law>
impact_outcome collide(const Law& law, const tilth::material_table& materials, const body_state& a, const body_state& b,
                       double time_step) {
  auto sim = make_pair_sim(law, materials, time_step);
  sim.add_sphere({a.position, grain_radius, 0, a.velocity, a.spin});
  sim.add_sphere({b.position, grain_radius, 0, b.velocity, b.spin});
  const double reach = 2.0 * grain_radius + law.interaction_range(sim.pair(0, 0), grain_radius, grain_radius);
  impact_outcome out;
  out.kinetic_energy_before = sim.kinetic_energy();
  bool touched = false, apart = false;
  double previous_overlap = 2.0 * grain_radius - (a.position - b.position).norm(), previous_time = 0.0, start = 0.0;
  const auto observe = [&](const auto& s) {
    const auto& p = s.particles();
    const double distance = (p.position[0] - p.position[1]).norm();
    const double overlap = 2.0 * grain_radius - distance;
    const double crossing = previous_time + s.time_step() * previous_overlap / (previous_overlap - overlap);
    if (!touched && overlap > 0.0) {
      touched = true;
      start = crossing;
    }
    if (touched && overlap > 0.0) ++out.contact_steps;
    if (touched && overlap <= 0.0 && previous_overlap > 0.0) out.contact_duration = crossing - start;
    previous_overlap = overlap;
    previous_time = s.time();
    apart = touched && distance > reach * (1.0 + 1e-6);
  };
  const std::uint64_t limit = 2000000;
  sim.run(limit, observe, 1, [&](const auto&) { return apart; });
  if (!apart) throw std::runtime_error("collide: the spheres did not part");
  const auto& p = sim.particles();
  out.a = {p.position[0], p.velocity[0], p.angular_velocity[0]};
  out.b = {p.position[1], p.velocity[1], p.angular_velocity[1]};
  out.kinetic_energy_after = sim.kinetic_energy();
  return out;
}

}  // namespace tilth_test
