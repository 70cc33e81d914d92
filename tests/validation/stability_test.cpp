// Time step refusal and divergence diagnosis.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "approx.hpp"
#include "tilth/clump/clump_template.hpp"
#include "tilth/clump/mass_properties.hpp"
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
    CHECK(tilth::rayleigh_time_step(2e-3, 2600, 1e6, 0.3) == tilth_test::approx(3.46e-4).epsilon(0.005));
    CHECK(tilth::rayleigh_time_step(2e-3, 2600, 1e7, 0.3) == tilth_test::approx(1.09e-4).epsilon(0.005));
    CHECK(tilth::rayleigh_time_step(5e-3, 250, 1e8, 0.4) == tilth_test::approx(2.64e-5).epsilon(0.005));
  }

  TEST_CASE("Rayleigh time step: the fit against the Rayleigh wave speed of elasticity theory, within 0.5 %") {
    // T_R = pi R / c_R: the time a Rayleigh wave takes over half the sphere. c_R = xi c_s, c_s =
    // sqrt(G / rho), where x = xi^2 is the root in (0, 1) of Rayleigh's equation
    //   x^3 - 8 x^2 + (24 - 16 k) x - 16 (1 - k) = 0,  k = c_s^2 / c_p^2 = (1 - 2 nu) / (2 (1 - nu))
    // (Rayleigh 1885; Achenbach, Wave Propagation in Elastic Solids, 1973, §5.11), solved here by
    // bisection and checked against the published xi = 0.9194 at nu = 0.25. The engine's
    // 0.1631 nu + 0.8766 is a linear fit of xi (EDEM, LIGGGHTS): within 0.5 % of it for every nu.
    const auto xi = [](double nu) {
      const double k = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
      const auto f = [k](double x) { return ((x - 8.0) * x + (24.0 - 16.0 * k)) * x - 16.0 * (1.0 - k); };
      double lo = 1e-6, hi = 1.0;  // f(lo) < 0 < f(1) = 1
      for (int it = 0; it < 200; ++it) (f(0.5 * (lo + hi)) < 0.0 ? lo : hi) = 0.5 * (lo + hi);
      return std::sqrt(0.5 * (lo + hi));
    };
    CHECK(xi(0.25) == tilth_test::approx(0.9194).epsilon(1e-4));
    const double radius = 2e-3, density = 2600.0, shear = 1e7;
    double worst = 0.0;
    for (double nu : {0.0, 0.1, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.49}) {
      const double exact = std::numbers::pi * radius / (xi(nu) * std::sqrt(shear / density));
      const double fitted = tilth::rayleigh_time_step(radius, density, shear, nu);
      worst = std::max(worst, std::abs(fitted / exact - 1.0));
      CAPTURE(nu);
      CHECK(fitted == tilth_test::approx(exact).epsilon(0.005));
    }
    MESSAGE("largest difference of the fitted Rayleigh step from elasticity theory: " << worst);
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

namespace {

// A sphere squeezed between two parallel plates, each overlapping it by `overlap`.
struct squeezed_sphere {
  tilth::material_table materials;
  tilth::material_id grain{}, plate{};
  double radius = 1e-3, overlap = 2e-5;
};

sim_type squeeze(squeezed_sphere& w, double dt, double restitution = 0.5) {
  w.grain = w.materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e8, 0.3));
  w.plate = w.materials.add(tilth::material::rigid_wall("plate"));
  w.materials.set_default_interaction(restitution, 0.5, 0.0);
  tilth::simulation_settings settings;
  settings.time_step = dt;
  settings.gravity = tilth::vec3::Zero();
  settings.allow_unstable_time_step = true;
  sim_type sim(w.materials, settings);
  sim.add_sphere({tilth::vec3::Zero(), w.radius, w.grain});
  const double gap = w.radius - w.overlap;
  sim.add_wall(tilth::plane::through(tilth::vec3(0, 0, -gap), tilth::vec3::UnitZ(), w.plate));
  sim.add_wall(tilth::plane::through(tilth::vec3(0, 0, gap), -tilth::vec3::UnitZ(), w.plate));
  return sim;
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("the stiffest mode of a squeezed sphere is its rocking on the tangential springs") {
    squeezed_sphere w;
    sim_type sim = squeeze(w, 1e-7);
    const tilth::pair_parameters pair = sim.material_pair(w.grain, w.plate);
    const double mass = sim.particles().mass[0], inertia = sim.particles().moment_of_inertia[0];
    const double a = std::sqrt(w.radius * w.overlap), lever = w.radius - 0.5 * w.overlap;
    const double kn = 2.0 * pair.effective_youngs_modulus * a, kt = 8.0 * pair.effective_shear_modulus * a;
    // Rocking (two contacts at +-lever) beats the normal (2 kn / m) and sliding (2 kt / m) modes.
    const double rocking = 2.0 * kt * lever * lever / inertia;
    REQUIRE(rocking > 2.0 * kn / mass);
    const auto mode = sim.stiffest_mode();
    CHECK(mode.angular_frequency == tilth_test::approx(std::sqrt(rocking)).epsilon(1e-6));
    const double damping = 2.0 * pair.tangential_damping_per_root * std::sqrt(a * mass) * lever * lever / inertia;
    CHECK(mode.damping_ratio == tilth_test::approx(0.5 * damping / std::sqrt(rocking)).epsilon(1e-6));
    CHECK(mode.damping_ratio > 0.1);  // the damping counts in the step
    const double z = mode.damping_ratio;
    CHECK(mode.critical_time_step ==
          tilth_test::approx(2.0 * (std::sqrt(1.0 + z * z) - z) / mode.angular_frequency).epsilon(1e-12));
  }

  TEST_CASE("the engine rocks stably just below the stiffest mode's critical step and diverges just above") {
    // Belytschko's damped bound, not 2 / omega: at e = 0.3 (the soil's) zeta = 0.72 and the
    // undamped bound would be 1.96 times too long. Measured by bisection: the engine's
    // threshold lies within 0.2 % of the bound at e = 0.9, 0.5, 0.3 and 0.1.
    for (const double restitution : {0.9, 0.3}) {
      CAPTURE(restitution);
      squeezed_sphere probe;
      const auto mode = squeeze(probe, 1e-7, restitution).stiffest_mode();
      const auto largest_spin = [&](double fraction) {
        squeezed_sphere w;
        sim_type sim = squeeze(w, fraction * mode.critical_time_step, restitution);
        sim.particles().angular_velocity[0] = tilth::vec3(1e-3, 0, 0);
        double largest = 0.0;
        try {
          for (int s = 0; s < 400; ++s) {
            sim.step();
            largest = std::max(largest, sim.particles().angular_velocity[0].norm());
          }
        } catch (const tilth::stability_error&) {
          return std::numeric_limits<double>::infinity();
        }
        return largest;
      };
      CHECK(largest_spin(0.95) < 2e-3);
      CHECK(largest_spin(1.05) > 1.0);
    }
  }

  TEST_CASE("a squeezed clump's stiffest mode turns the body about its own axes") {
    // A dumbbell (members radius R at +-L/2, overlapping) lying along a line 30 degrees from x,
    // squeezed between two plates: four member contacts. Its modes do not couple (the contacts
    // are symmetric): translation 4 kn / M along the normal and 4 kt / M across it, roll about
    // the dumbbell's axis 4 kt c^2 / I_axial, yaw 4 kt (L/2)^2 / I_transverse and pitch
    // 4 (kt c^2 + kn (L/2)^2) / I_transverse, c = R - delta/2 the contact lever.
    squeezed_sphere w;
    w.grain = w.materials.add(tilth::material::from_youngs_modulus("grain", 2500, 1e8, 0.3));
    w.plate = w.materials.add(tilth::material::rigid_wall("plate"));
    w.materials.set_default_interaction(0.5, 0.5, 0.0);
    tilth::simulation_settings settings;
    settings.time_step = 1e-7;
    settings.gravity = tilth::vec3::Zero();
    sim_type sim(w.materials, settings);
    const double R = w.radius, L = 1.5 * R;
    const tilth::clump_template shape{"dumbbell", {{tilth::vec3(0.5 * L, 0, 0), R}, {tilth::vec3(-0.5 * L, 0, 0), R}}};
    const auto props = tilth::mass_properties(shape, 2500.0);
    sim.add_clump(shape, props, w.grain, tilth::vec3::Zero(),
                  Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 6.0, tilth::vec3::UnitZ())));
    const double gap = R - w.overlap;
    sim.add_wall(tilth::plane::through(tilth::vec3(0, 0, -gap), tilth::vec3::UnitZ(), w.plate));
    sim.add_wall(tilth::plane::through(tilth::vec3(0, 0, gap), -tilth::vec3::UnitZ(), w.plate));
    const tilth::pair_parameters pair = sim.material_pair(w.grain, w.plate);
    const double a = std::sqrt(R * w.overlap), c = R - 0.5 * w.overlap;
    const double kn = 2.0 * pair.effective_youngs_modulus * a, kt = 8.0 * pair.effective_shear_modulus * a;
    const double M = props.mass, axial = props.principal_moments.minCoeff(),
                 transverse = props.principal_moments.maxCoeff();
    const double modes[] = {4 * kn / M, 4 * kt / M, 4 * kt * c * c / axial, kt * L * L / transverse,
                            (4 * kt * c * c + kn * L * L) / transverse};
    double stiffest = 0.0;
    for (double m : modes) stiffest = std::max(stiffest, m);
    const auto mode = sim.stiffest_mode();
    CHECK(mode.angular_frequency == tilth_test::approx(std::sqrt(stiffest)).epsilon(1e-6));
  }
}
