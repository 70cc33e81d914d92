// EDEM type A rolling friction (physics.md §2.1) on a level plane.
#include <doctest/doctest.h>

#include <cmath>

#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/simulation.hpp"

namespace {

struct rolling_case {
  double radius = 5e-3, density = 7800, youngs = 1e9, poisson = 0.3, rolling_friction = 0.05;
};

auto make_sim(const rolling_case& c, double speed, bool limiter = false) {
  tilth::material_table materials;
  const auto ball = materials.add(tilth::material::from_youngs_modulus("ball", c.density, c.youngs, c.poisson));
  materials.set_default_interaction(0.5, 0.5, c.rolling_friction);
  tilth::simulation_settings settings;
  settings.time_step = 1e-6;
  settings.domain_lower = tilth::vec3(-1, -1, -0.1);
  settings.domain_upper = tilth::vec3(1, 1, 0.1);
  tilth::hertz_mindlin law;
  law.rolling().anti_reversal_limiter = limiter;
  tilth::simulation<tilth::hertz_mindlin, tilth::no_bonds, tilth::velocity_verlet, tilth::brute_force> sim(
      materials, settings, law);
  sim.add_wall(tilth::plane::through(tilth::vec3::Zero(), tilth::vec3::UnitZ(), ball));
  // Start at the Hertz static overlap so the normal force is m g from the first step.
  const double mass = c.density * 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
  const double e_star = c.youngs / (1 - c.poisson * c.poisson);
  const double delta = std::pow(3 * mass * 9.81 / (4 * e_star * std::sqrt(c.radius)), 2.0 / 3.0);
  // Rolling in +x about +y: v = w (R - delta/2), the lever arm the engine uses.
  sim.add_sphere({tilth::vec3(0, 0, c.radius - delta), c.radius, ball, tilth::vec3(speed, 0, 0),
                  tilth::vec3(0, speed / (c.radius - 0.5 * delta), 0)});
  return sim;
}

}  // namespace

TEST_SUITE("validation") {

TEST_CASE("a sphere rolling on a plane decelerates at (5/7) mu_r g within 1 %") {
  // I dw/dt = -R f - mu_r m g R, m dv/dt = f, v = w R  =>  dv/dt = -mu_r g / (1 + I/(m R^2)).
  const rolling_case c;
  auto sim = make_sim(c, 0.1);
  sim.run(50000);  // 0.05 s: let the start-up transient die out
  const double t1 = sim.time(), v1 = sim.particles().velocity[0].x();
  sim.run(150000);
  const double t2 = sim.time(), v2 = sim.particles().velocity[0].x();
  const double measured = (v2 - v1) / (t2 - t1);
  const double expected = -5.0 / 7.0 * c.rolling_friction * 9.81;
  CHECK(v2 > 0.0);  // still rolling
  CHECK(measured == doctest::Approx(expected).epsilon(0.01));
}

TEST_CASE("a sphere at rest on a level plane stays at rest") {
  const rolling_case c;
  for (bool limiter : {false, true}) {
    auto sim = make_sim(c, 0.0, limiter);
    const double z0 = sim.particles().position[0].z();
    sim.run(100000);
    const auto& p = sim.particles();
    CHECK(p.velocity[0].head<2>().norm() == 0.0);
    CHECK(p.angular_velocity[0].norm() == 0.0);
    CHECK(std::abs(p.position[0].z() - z0) < 1e-3 * c.radius);
  }
}

TEST_CASE("with the anti-reversal limiter a spinning sphere comes to rest without reversing") {
  const rolling_case c;
  auto sim = make_sim(c, 0.0, true);
  sim.particles().angular_velocity[0] = tilth::vec3(0, 0, 5.0);  // spin about the normal
  double previous = 5.0;
  bool reversed = false;
  for (int k = 0; k < 400; ++k) {
    sim.run(500);
    const double w = sim.particles().angular_velocity[0].z();
    reversed = reversed || w < -1e-12;
    previous = w;
  }
  CHECK_FALSE(reversed);
  CHECK(std::abs(previous) < 1e-9);
}

}  // TEST_SUITE
