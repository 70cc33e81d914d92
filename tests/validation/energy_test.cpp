// An elastic (e = 1), frictionless gas of spheres in a closed box conserves energy
// (kinetic + Hertz elastic (8/15) E* sqrt(R*) delta^{5/2}); with restitution, friction and
// rolling friction it never gains energy between collisions.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>

#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/core/random_stream.hpp"
#include "tilth/geometry/box_walls.hpp"
#include "tilth/integrate/time_step.hpp"
#include "tilth/simulation.hpp"

namespace {

template <class Sim>
double hertz_potential(const Sim& sim) {
  const auto& p = sim.particles();
  double u = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double delta = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).norm();
      if (delta <= 0) continue;
      const double r = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
      u += 8.0 / 15.0 * sim.pair(p.material[i], p.material[j]).effective_youngs_modulus * std::sqrt(r) *
           std::pow(delta, 2.5);
    }
    for (const auto& w : sim.walls()) {
      const double delta = p.radius[i] - w.signed_distance(p.position[i]);
      if (delta <= 0) continue;
      u += 8.0 / 15.0 * sim.pair(p.material[i], w.material).effective_youngs_modulus * std::sqrt(p.radius[i]) *
           std::pow(delta, 2.5);
    }
  }
  return u;
}

/// A gas of n^3 spheres (1 mm, 2500 kg/m^3, E 1e7) in a 12 mm box at 0.5 m/s in random
/// directions (and, with `spin`, random spins of 0.5 m/s / R), 50 steps per Hertz contact.
tilth::simulation<tilth::hertz_mindlin> gas_box(double restitution, double friction, double rolling_friction, int n,
                                                std::uint64_t seed, bool spin) {
  tilth::material_table materials;
  const auto m = materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e7, 0.3));
  materials.set_default_interaction(restitution, friction, rolling_friction);
  const double radius = 1e-3, edge = 0.012, speed = 0.5;
  const double mass = 2500 * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
  const double contact_time = tilth::hertz_contact_time(0.5 * mass, 0.5 * radius, 1e7 / (2 * 0.91), 2 * speed);
  tilth::simulation_settings settings;
  settings.time_step = contact_time / 50.0;
  settings.gravity = tilth::vec3::Zero();
  settings.domain_lower = tilth::vec3::Constant(-0.001);
  settings.domain_upper = tilth::vec3::Constant(edge + 0.001);
  tilth::simulation<tilth::hertz_mindlin> sim(materials, settings, {}, tilth::verlet_list<>(0.2 * radius));
  for (const auto& w : tilth::box_walls(tilth::vec3::Zero(), tilth::vec3::Constant(edge), m)) sim.add_wall(w);
  tilth::random_stream random(seed);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const tilth::vec3 v(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
        tilth::vec3 w = tilth::vec3::Zero();
        if (spin) w = tilth::vec3(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)).normalized();
        sim.add_sphere({tilth::vec3(x + 0.5, y + 0.5, z + 0.5) * (edge / n), radius, m, speed * v.normalized(),
                        (speed / radius) * w});
      }
  return sim;
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("an elastic frictionless gas in a box conserves energy within 0.1 % over more than 10000 collisions") {
    auto sim = gas_box(1.0, 0.0, 0.0, 4, 7, false);
    const double e0 = sim.kinetic_energy() + hertz_potential(sim);
    double worst = 0.0;
    std::size_t contact_steps = 0;
    sim.run(
        200000,
        [&](const auto& s) {
          contact_steps += s.contact_count() + s.wall_contact_count();
          worst = std::max(worst, std::abs(s.kinetic_energy() + hertz_potential(s) - e0) / e0);
        },
        100);
    const double collisions = static_cast<double>(contact_steps) * 100.0 / 50.0;  // ~50 steps per contact
    MESSAGE("collisions ~ " << collisions << ", worst relative energy error " << worst);
    CHECK(collisions > 10000);
    CHECK(worst < 1e-3);
  }

  TEST_CASE("with restitution, friction and rolling friction a gas never gains energy between collisions") {
    // Dissipation must only take: at every moment no sphere touches anything (free flight, the
    // kinetic energy is all there is), the energy must not exceed the last such moment's. The
    // spheres are launched spinning so the tangential springs and rolling friction work from the
    // first contact. A tangential spring that returned more than it stored (a history rotation
    // or a Coulomb cap gone wrong) would show as a gain.
    auto sim = gas_box(0.7, 0.5, 0.1, 3, 11, true);
    const double e0 = sim.kinetic_energy();
    double last_free = e0, worst_gain = 0.0;
    std::size_t free_moments = 0, contact_samples = 0;
    sim.run(
        100000,
        [&](const auto& s) {
          if (s.contact_count() + s.wall_contact_count() > 0) {
            ++contact_samples;
            return;
          }
          const double e = s.kinetic_energy();
          worst_gain = std::max(worst_gain, (e - last_free) / e0);
          last_free = e;
          ++free_moments;
        },
        5);
    MESSAGE("free moments " << free_moments << ", samples in contact " << contact_samples << ", energy left "
                            << last_free / e0 << ", largest gain " << worst_gain << " of the start");
    CHECK(free_moments > 100);
    CHECK(contact_samples > 1000);  // many collisions between them
    CHECK(last_free < 0.5 * e0);    // dissipative indeed
    CHECK(worst_gain <= 1e-12);
  }

}  // TEST_SUITE
