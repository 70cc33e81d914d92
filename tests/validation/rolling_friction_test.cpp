// EDEM type A rolling friction (docs/physics.md §2.1) on a level plane.
#include <doctest/doctest.h>

#include <cmath>

#include "approx.hpp"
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
    CHECK(measured == tilth_test::approx(expected).epsilon(0.01));
  }

  TEST_CASE("explicit type A: a rolling sphere stops, then chatters within one step's torque impulse") {
    // Started rolling (where the torque acts), not at rest (where it is zero by construction).
    // It stops after v0 / a, a = (5/7) mu_r g. After that the explicit torque mu_r m g R flips
    // with the spin every step or few (EDEM's form): the spin can never exceed one step's
    // impulse over the sphere's inertia, mu_r m g R dt / (2/5 m R^2) = 2.5 mu_r g dt / R, and
    // the chatter averages out (the centre stays within 1e-4 R). The limiter stops the flips.
    const rolling_case c;
    const double v0 = 0.1, a = 5.0 / 7.0 * c.rolling_friction * 9.81, dt = 1e-6;
    const double impulse_spin = 2.5 * c.rolling_friction * 9.81 * dt / c.radius;
    for (bool limiter : {false, true}) {
      CAPTURE(limiter);
      auto sim = make_sim(c, v0, limiter);
      sim.run(static_cast<std::uint64_t>(1.1 * v0 / a / dt));  // past the stop
      const double x_stop = sim.particles().position[0].x();
      CHECK(x_stop == tilth_test::approx(v0 * v0 / (2 * a)).epsilon(0.02));
      double largest_spin = 0.0;
      sim.run(50000,
              [&](const auto& s) { largest_spin = std::max(largest_spin, s.particles().angular_velocity[0].norm()); });
      MESSAGE("after the stop: largest spin " << largest_spin << " rad/s, bound " << impulse_spin << " rad/s, creep "
                                              << sim.particles().position[0].x() - x_stop << " m");
      CHECK(largest_spin <= impulse_spin * (1.0 + 1e-9));
      if (limiter) CHECK(largest_spin < 1e-3 * impulse_spin);  // no flips: at rest to rounding
      CHECK(std::abs(sim.particles().position[0].x() - x_stop) < 1e-4 * c.radius);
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

namespace {

/// A sphere resting on a level plane under gravity tilted by `angle` in x (an incline), with
/// type A rolling friction integrated implicitly or explicitly, at time step dt.
auto make_incline(const rolling_case& c, double angle, bool implicit, double dt) {
  tilth::material_table materials;
  const auto ball = materials.add(tilth::material::from_youngs_modulus("ball", c.density, c.youngs, c.poisson));
  materials.set_default_interaction(0.5, 0.9, c.rolling_friction);  // static friction 0.9: it rolls, never slides
  tilth::simulation_settings settings;
  settings.time_step = dt;
  settings.gravity = 9.81 * tilth::vec3(std::sin(angle), 0, -std::cos(angle));
  settings.domain_lower = tilth::vec3(-1, -1, -0.1);
  settings.domain_upper = tilth::vec3(1, 1, 0.1);
  tilth::hertz_mindlin law;
  law.rolling().integration =
      implicit ? tilth::constant_torque::scheme::implicit : tilth::constant_torque::scheme::explicit_torque;
  tilth::simulation<tilth::hertz_mindlin, tilth::no_bonds, tilth::velocity_verlet, tilth::brute_force> sim(
      materials, settings, law);
  sim.add_wall(tilth::plane::through(tilth::vec3::Zero(), tilth::vec3::UnitZ(), ball));
  const double mass = c.density * 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
  const double e_star = c.youngs / (1 - c.poisson * c.poisson);
  const double delta = std::pow(3 * mass * 9.81 * std::cos(angle) / (4 * e_star * std::sqrt(c.radius)), 2.0 / 3.0);
  sim.add_sphere({tilth::vec3(0, 0, c.radius - delta), c.radius, ball});
  return sim;
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE(
      "implicit type A: below the rolling-friction angle a sphere on an incline stays at rest, at any time step") {
    // Rolling resistance mu_r m g cos(theta) R against the gravity moment m g sin(theta) R: at rest
    // while tan(theta) < mu_r. The explicit torque flips with the spin every step and lets the
    // sphere creep down; the implicit one holds it, at both steps.
    const rolling_case c;
    const double angle = std::atan(0.8 * c.rolling_friction);
    std::vector<double> held;
    for (double dt : {1e-6, 2.5e-7}) {
      CAPTURE(dt);
      auto sim = make_incline(c, angle, true, dt);
      sim.run(static_cast<std::uint64_t>(0.05 / dt));
      const double x = sim.particles().position[0].x();
      held.push_back(x);
      CHECK(std::abs(x) < 1e-4 * c.radius);  // the tangential spring's elastic give only (~6e-6 R)
      CHECK(sim.particles().angular_velocity[0].norm() < 1e-9);
      auto explicit_sim = make_incline(c, angle, false, dt);
      explicit_sim.run(static_cast<std::uint64_t>(0.05 / dt));
      MESSAGE("dt " << dt << " s: after 0.05 s the sphere moved " << x << " m (implicit), "
                    << explicit_sim.particles().position[0].x() << " m (explicit)");
    }
    CHECK(held[1] == tilth_test::approx(held[0]).epsilon(0.01));  // the same state at both steps
  }

  TEST_CASE("implicit type A: above the rolling-friction angle a sphere rolls at (5/7) g (sin - mu_r cos)") {
    // m a = m g sin - f, I a / R = f R - mu_r m g cos R  =>  a = (5/7) g (sin - mu_r cos) (I = 2/5 m R^2).
    const rolling_case c;
    const double angle = std::atan(3.0 * c.rolling_friction);
    auto sim = make_incline(c, angle, true, 1e-6);
    sim.run(20000);  // the start-up (the tangential spring loads) dies out
    const double t1 = sim.time(), v1 = sim.particles().velocity[0].x();
    sim.run(100000);
    const double measured = (sim.particles().velocity[0].x() - v1) / (sim.time() - t1);
    const double expected = 5.0 / 7.0 * 9.81 * (std::sin(angle) - c.rolling_friction * std::cos(angle));
    CHECK(measured == tilth_test::approx(expected).epsilon(0.01));
  }

  TEST_CASE("implicit type A: a rolling sphere stops where (5/7) mu_r g stops it, then rests without chatter") {
    // Deceleration a = (5/7) mu_r g on the level: it stops after v0^2 / (2 a).
    const rolling_case c;
    const double v0 = 0.1, a = 5.0 / 7.0 * c.rolling_friction * 9.81;
    auto sim = make_incline(c, 0.0, true, 1e-6);
    auto& p = sim.particles();
    const double lever = c.radius - 0.5 * (c.radius - p.position[0].z());  // R - delta/2, the engine's lever arm
    p.velocity[0] = tilth::vec3(v0, 0, 0);
    p.angular_velocity[0] = tilth::vec3(0, v0 / lever, 0);
    const double x0 = p.position[0].x();
    double stopped_at = -1.0;
    for (int k = 0; k < 4000 && stopped_at < 0.0; ++k) {
      sim.run(100);
      if (sim.particles().angular_velocity[0].norm() == 0.0) stopped_at = sim.particles().position[0].x() - x0;
    }
    REQUIRE(stopped_at > 0.0);
    CHECK(stopped_at == tilth_test::approx(v0 * v0 / (2 * a)).epsilon(0.02));
    sim.run(50000);  // then at rest: no spin at all, no creep
    CHECK(sim.particles().angular_velocity[0].norm() == 0.0);
    CHECK(std::abs(sim.particles().position[0].x() - x0 - stopped_at) < 1e-4 * c.radius);
  }

}  // TEST_SUITE
