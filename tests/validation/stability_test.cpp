// Time step refusal and divergence diagnosis.
#include <doctest/doctest.h>

#include <limits>
#include <string>

#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/integrate/time_step.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/neighbour/linked_cell.hpp"
#include "tilth/neighbour/verlet_list.hpp"
#include "tilth/simulation.hpp"

namespace {

using sim_type = tilth::simulation<tilth::hertz_mindlin, tilth::no_bonds, tilth::velocity_verlet, tilth::brute_force>;

sim_type two_spheres(double dt, bool allow_unstable) {
  tilth::material_table materials;
  const auto m = materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e8, 0.3));
  tilth::simulation_settings settings;
  settings.time_step = dt;
  settings.gravity = tilth::vec3::Zero();
  settings.allow_unstable_time_step = allow_unstable;
  sim_type sim(materials, settings);
  sim.add_sphere({tilth::vec3(0, 0, 0), 1e-3, m});
  sim.add_sphere({tilth::vec3(0, 0, 1.9e-3), 1e-3, m});  // 10 % overlap: strong repulsion
  return sim;
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("Rayleigh time step matches the worked examples of docs/physics.md §6") {
    CHECK(tilth::rayleigh_time_step(2e-3, 2600, 1e6, 0.3) == doctest::Approx(3.46e-4).epsilon(0.005));
    CHECK(tilth::rayleigh_time_step(2e-3, 2600, 1e7, 0.3) == doctest::Approx(1.09e-4).epsilon(0.005));
    CHECK(tilth::rayleigh_time_step(5e-3, 250, 1e8, 0.4) == doctest::Approx(2.64e-5).epsilon(0.005));
  }

  TEST_CASE("a time step above the stable limit is refused, naming the parameter and a stable value") {
    sim_type sim = two_spheres(1e-3, false);
    try {
      sim.step();
      FAIL("no parameter_error");
    } catch (const tilth::parameter_error& e) {
      CHECK(e.parameter() == "time_step");
      CHECK(std::string(e.what()).find("allow_unstable_time_step") != std::string::npos);
    }
  }

  TEST_CASE("a run that blows up stops with a stability_error that gives a stable time step") {
    const double rayleigh = tilth::rayleigh_time_step(1e-3, 2500, 1e8 / 2.6, 0.3);
    sim_type sim = two_spheres(3.0 * rayleigh, true);
    try {
      sim.run(1000);
      FAIL("no stability_error");
    } catch (const tilth::stability_error& e) {
      MESSAGE(std::string(e.what()));
      CHECK(e.stable_time_step() > 0.0);
      CHECK(e.stable_time_step() < 3.0 * rayleigh);
      CHECK(e.step() < 1000);
    }
  }

  TEST_CASE("a stable time step runs: 20 % of Rayleigh keeps the overlapping pair bounded") {
    const double rayleigh = tilth::rayleigh_time_step(1e-3, 2500, 1e8 / 2.6, 0.3);
    sim_type sim = two_spheres(0.2 * rayleigh, false);
    CHECK_NOTHROW(sim.run(2000));
    CHECK(sim.particles().velocity[0].allFinite());
  }

  TEST_CASE("a sphere that leaves the domain stops the run with a diagnosis") {
    tilth::material_table materials;
    const auto m = materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e8, 0.3));
    tilth::simulation_settings settings;
    settings.time_step = 1e-6;
    settings.gravity = tilth::vec3::Zero();
    settings.domain_lower = tilth::vec3::Constant(-0.01);
    settings.domain_upper = tilth::vec3::Constant(0.01);
    sim_type sim(materials, settings);
    sim.add_sphere({tilth::vec3(0.0095, 0, 0), 1e-3, m, tilth::vec3(10.0, 0, 0)});
    CHECK_THROWS_AS(sim.run(1000), tilth::stability_error);
  }

  TEST_CASE("a non-finite velocity anywhere stops the run with a diagnosis naming the sphere") {
    // The passes over the spheres keep the largest squared speed; a NaN must not be lost in
    // that maximum, whatever its sign, with slower spheres before it and faster ones after
    // (this test fails with a maximum that drops a NaN).
    for (const double bad : {std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN()}) {
      tilth::material_table materials;
      const auto m = materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e8, 0.3));
      tilth::simulation_settings settings;
      settings.time_step = 1e-6;
      settings.gravity = tilth::vec3::Zero();
      // A Verlet list with a skin: no rebuild (and no domain check) until the drift bound,
      // built from that maximum, reaches half the skin.
      using listed = tilth::simulation<tilth::hertz_mindlin, tilth::no_bonds, tilth::velocity_verlet,
                                       tilth::verlet_list<tilth::linked_cell>>;
      listed sim(materials, settings, {}, tilth::verlet_list<tilth::linked_cell>(2e-4));
      for (int k = 0; k < 5; ++k) sim.add_sphere({tilth::vec3(0.01 * k, 0, 0), 1e-3, m, tilth::vec3(0.1 * k, 0, 0)});
      sim.run(3);
      sim.particles().velocity[2][1] = bad;
      try {
        sim.run(10);
        FAIL("no stability_error");
      } catch (const tilth::stability_error& e) {
        // Either diagnosis names it: the runaway check ("non-finite") or, when the NaN first
        // forces a neighbour rebuild, the domain check (a "nan" coordinate).
        const std::string what = e.what();
        CHECK((what.find("non-finite") != std::string::npos || what.find("nan") != std::string::npos));
        CHECK(what.find("id " + std::to_string(sim.particles().id[2])) != std::string::npos);
        CHECK(e.step() <= 4);
      }
    }
  }

}  // TEST_SUITE
