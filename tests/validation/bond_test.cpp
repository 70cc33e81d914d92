// Parallel bonds (docs/physics.md §4.4): tension, shear, twist and bending each break at the
// analytic displacement or angle within 1 %; a rigidly turning pair carries its bond forces
// along unchanged; the axial vibration frequency is sqrt(S_n A / m*) within 1 %; a bonded
// chain deflects under its weight as the rigid-link model predicts within 0.03 %; the time
// step is checked against the stiffest bond; bad parameters are refused; the threaded update
// gives the same bytes on any thread count.
#include <doctest/doctest.h>

#include <vector>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <numbers>
#include <tuple>

#include "approx.hpp"
#include "tilth/bond/parallel_bonds.hpp"
#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/contact/hertz_mindlin_jkr.hpp"
#include "tilth/core/random_stream.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/scenario/bond_rig.hpp"
#include "tilth/simulation.hpp"

namespace {

using std::numbers::pi;

tilth::bond_parameters family(double sigma_c = 1e6, double tau_c = 2e5) {
  tilth::bond_parameters f;
  f.family = "test";
  f.normal_stiffness_per_area = 1e10;
  f.shear_stiffness_per_area = 4e9;
  f.critical_normal_stress = sigma_c;
  f.critical_shear_stress = tau_c;
  return f;  // R_B = 1.2 x mean radius
}

/// Bond settings without the time-step check (the rig's steps are the test's choice).
tilth::bond_settings unchecked() {
  tilth::bond_settings settings;
  settings.min_steps_per_period = settings.warn_steps_per_period = 1e-300;
  return settings;
}

double break_at(const std::vector<tilth::bond_pull_point>& curve) {
  REQUIRE(!curve.empty());
  REQUIRE_FALSE(curve.back().intact);
  return curve.back().displacement;
}

/// Velocity Verlet that leaves spheres with zero inverse mass where they are (a clamp).
struct clamped_verlet {
  static constexpr int order = 2;
  static void kick_drift(const tilth::motion_arrays& s, std::size_t i, const tilth::vec3& g, double dt) {
    if (s.inverse_mass[i] == 0.0) return;
    tilth::velocity_verlet::kick_drift(s, i, g, dt);
  }
  static void kick(const tilth::motion_arrays& s, std::size_t i, const tilth::vec3& g, double dt) {
    if (s.inverse_mass[i] == 0.0) return;
    tilth::velocity_verlet::kick(s, i, g, dt);
  }
};

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("a bond breaks in tension, shear, twist and bending at the analytic displacement within 1 %") {
    const double r = 1e-3, rb = 1.2 * r;
    const auto f = family();
    const double area = pi * rb * rb;
    struct mode_case {
      tilth::bond_load load;
      double expected;
      tilth::bond_failure failure;
    };
    const mode_case modes[] = {
        {tilth::bond_load::tension, f.critical_normal_stress / f.normal_stiffness_per_area,
         tilth::bond_failure::tension},
        {tilth::bond_load::shear, f.critical_shear_stress / f.shear_stiffness_per_area, tilth::bond_failure::shear},
        {tilth::bond_load::twist, f.critical_shear_stress / (f.shear_stiffness_per_area * rb),
         tilth::bond_failure::shear},
        {tilth::bond_load::bending, f.critical_normal_stress / (f.normal_stiffness_per_area * rb),
         tilth::bond_failure::tension}};
    for (const auto& m : modes) {
      CAPTURE(static_cast<int>(m.load));
      const double dt = 1e-3, rate = m.expected / 4000.0 / dt;  // 4000 steps to failure
      const auto curve = tilth::pull_bonded_pair(r, f, m.load, rate, dt, 10000);
      CHECK(break_at(curve) == tilth_test::approx(m.expected).epsilon(0.01));
      // Linear before failure: the analytic stiffness (S_n A, S_t A, S_t J, S_n J/2) at mid-way.
      const auto& mid = curve[curve.size() / 2];
      const double stiffness = m.load == tilth::bond_load::tension ? f.normal_stiffness_per_area * area
                               : m.load == tilth::bond_load::shear ? f.shear_stiffness_per_area * area
                               : m.load == tilth::bond_load::twist
                                   ? f.shear_stiffness_per_area * pi * std::pow(rb, 4) / 2
                                   : f.normal_stiffness_per_area * pi * std::pow(rb, 4) / 4;
      CHECK(mid.load == tilth_test::approx(stiffness * mid.displacement).epsilon(0.005));
    }
  }

  TEST_CASE("bond failure is recorded: event time, mode, centre and ids; intact series") {
    const double r = 1e-3;
    tilth::bond_table table(1);
    table.set(0, 0, family());
    tilth::parallel_bonds bonds(table, unchecked());
    tilth::bond_rig rig(1e-3);
    auto& p = rig.particles();
    p.add_sphere({tilth::vec3(0, 0, 2 * r), r, 0}, 1000.0);
    p.add_sphere({tilth::vec3(0, 0, 0), r, 0}, 1000.0);
    p.add_sphere({tilth::vec3(0, 0, 10 * r), r, 0}, 1000.0);  // too far: no bond
    bonds.form_now(rig);
    REQUIRE(bonds.intact_count() == 1);
    p.velocity[0] = tilth::vec3(0, 0, 1e-4 / 1000.0 / 1e-3);  // 1e-4 m (the break) in 1000 steps
    for (int s = 0; s < 1100 && bonds.intact_count() == 1; ++s) rig.step(bonds);
    REQUIRE(bonds.break_events().size() == 1);
    const auto& e = bonds.break_events()[0];
    CHECK(e.mode == tilth::bond_failure::tension);
    CHECK(e.time == tilth_test::approx(1.0).epsilon(0.01));
    CHECK(e.position.z() == tilth_test::approx(r + 0.5e-4).epsilon(0.01));
    CHECK(((e.id_i == 0 && e.id_j == 1) || (e.id_i == 1 && e.id_j == 0)));
    CHECK(e.normal_stress >= 1e6);
    REQUIRE(bonds.intact_series().size() == 2);
    CHECK(bonds.intact_series()[1].second == 0);
    CHECK(bonds.formed_count(0) == 1);
    CHECK(bonds.intact_count(0) == 0);
  }

  TEST_CASE("bonds formed in two stages: the first keep their forces, the later form stress-free, once each") {
    // Two materials, two families (a-a and b-b); each pair starts touching. Family a-a forms
    // first and is stretched; then b-b forms. The bonds are those of a one-shot formation.
    const double r = 1e-3;
    tilth::bond_table table(2);
    table.set(0, 0, family(1e9, 1e9));
    table.set(1, 1, family(1e9, 1e9));
    const tilth::bond_settings settings = unchecked();
    const auto make = [&](tilth::bond_rig& rig) {
      auto& p = rig.particles();
      p.add_sphere({tilth::vec3(0, 0, 2 * r), r, 0}, 1000.0);
      p.add_sphere({tilth::vec3(0, 0, 0), r, 0}, 1000.0);
      p.add_sphere({tilth::vec3(0, 0, 12 * r), r, 1}, 1000.0);
      p.add_sphere({tilth::vec3(0, 0, 10 * r), r, 1}, 1000.0);
    };
    tilth::bond_rig rig(1e-4), once(1e-4);
    make(rig);
    make(once);
    tilth::parallel_bonds staged(table, settings), whole(table, settings);
    whole.form_now(once);
    staged.form_now(rig, {0});
    REQUIRE(staged.intact_count() == 1);
    CHECK(staged.family_formed(0));
    CHECK_FALSE(staged.family_formed(1));
    auto& p = rig.particles();
    p.velocity[0] = tilth::vec3(0, 0, 1e-6 / (100 * 1e-4));  // stretch 1 um over 100 steps
    for (int s = 0; s < 100; ++s) rig.step(staged);
    p.velocity[0] = tilth::vec3::Zero();
    rig.step(staged);
    const double pulled = staged.bonds()[0].normal_force;
    REQUIRE(pulled < 0.0);  // the stretched bond pulls
    // Its share of the strength: sigma = -F_n / A over sigma_c (1e9 Pa), R_B = 1.2 r.
    CHECK(staged.strength_used(0) == doctest::Approx(-pulled / (pi * 1.44 * r * r) / 1e9).epsilon(1e-12));
    CHECK(staged.strength_used(1) == 0.0);  // no bonds of that family yet
    staged.form_now(rig);                   // the families not formed yet: b-b
    REQUIRE(staged.intact_count() == 2);
    CHECK(staged.family_formed(1));
    const auto b = staged.bonds(), w = whole.bonds();
    REQUIRE(w.size() == 2);
    for (std::size_t k = 0; k < 2; ++k) {
      CAPTURE(k);
      CHECK(b[k].i == w[k].i);
      CHECK(b[k].j == w[k].j);
      CHECK(b[k].family == w[k].family);
    }
    CHECK(b[0].normal_force == pulled);  // kept
    CHECK(b[1].normal_force == 0.0);     // new, stress-free
    rig.step(staged);
    CHECK(staged.bonds()[0].normal_force == doctest::Approx(pulled).epsilon(1e-9));
    CHECK(staged.bonds()[1].normal_force == 0.0);
    // A family twice, or one the table lacks, is refused; form_now() with every family formed does nothing.
    CHECK_THROWS_AS(staged.form_now(rig, {0}), tilth::parameter_error);
    CHECK_THROWS_AS(staged.form_now(rig, {2}), tilth::parameter_error);
    staged.form_now(rig);
    CHECK(staged.intact_count() == 2);
  }

  TEST_CASE("one bond per pair, also where two neighbouring cells of the formation grid share a hash bucket") {
    // The formation grid's cells are 2 m r_max = 2.4 mm; cells (0, 1, 1) and (0, -1, -1) share
    // a bucket of its hash, and both neighbour (0, 0, 0): a pair from (0, 0, 0) to (0, 1, 1) was
    // found twice and got two bonds (twice the stiffness and strength).
    const double r = 1e-3;
    tilth::bond_table table(1);
    table.set(0, 0, family());
    tilth::parallel_bonds bonds(table, unchecked());
    tilth::bond_rig rig(1e-3);
    auto& p = rig.particles();
    p.add_sphere({tilth::vec3(0.1e-3, 2.3e-3, 2.3e-3), r, 0}, 1000.0);  // cell (0, 0, 0)
    p.add_sphere({tilth::vec3(0.1e-3, 2.5e-3, 2.5e-3), r, 0}, 1000.0);  // cell (0, 1, 1)
    bonds.form_now(rig);
    CHECK(bonds.intact_count() == 1);
  }

  TEST_CASE("a bonded pair turning rigidly keeps its bond forces, turned with it") {
    const double r = 1e-3;
    tilth::bond_table table(1);
    table.set(0, 0, family(1e9, 1e9));
    tilth::bond_settings settings;
    settings.min_steps_per_period = settings.warn_steps_per_period = 1e-300;
    const double dt = 1e-4;
    for (int axis_case = 0; axis_case < 2; ++axis_case) {
      CAPTURE(axis_case);
      tilth::parallel_bonds bonds(table, settings);
      tilth::bond_rig rig(dt);
      auto& p = rig.particles();
      p.add_sphere({tilth::vec3(0, 0, 2 * r), r, 0}, 1000.0);
      p.add_sphere({tilth::vec3(0, 0, 0), r, 0}, 1000.0);
      bonds.form_now(rig);
      // Load: stretch 1e-6 m and shear 2e-6 m along y.
      p.velocity[0] = tilth::vec3(0, 2e-6, 1e-6) / (100 * dt);
      for (int s = 0; s < 100; ++s) rig.step(bonds);
      const tilth::bond before = bonds.bonds()[0];
      // Turn the pair rigidly about the x axis through its centre (case 0) or about its own axis (case 1).
      const tilth::vec3 omega =
          (axis_case == 0 ? tilth::vec3(1, 0, 0) : tilth::vec3(before.normal)) * (0.5 * pi / (10000 * dt));
      // Chord velocities, so each step is an exact rotation and the pair is not stretched.
      const Eigen::AngleAxisd turn(omega.norm() * dt, omega.normalized());
      for (int s = 0; s < 10000; ++s) {
        const tilth::vec3 centre = 0.5 * (p.position[0] + p.position[1]);
        for (int k = 0; k < 2; ++k) {
          const tilth::vec3 arm = p.position[k] - centre;
          p.velocity[k] = (turn * arm - arm) / dt;
          p.angular_velocity[k] = omega;
        }
        rig.step(bonds);
      }
      const tilth::bond after = bonds.bonds()[0];
      REQUIRE(after.family == 0);
      MESSAGE("relative change: normal " << after.normal_force / before.normal_force - 1.0 << ", shear "
                                         << after.shear_force.norm() / before.shear_force.norm() - 1.0);
      // A quarter turn in 10000 steps of 1.6e-4 rad: the incremental update's step error, measured
      // -1.0e-9 (normal) and +1.6e-6 (shear) about x, 0 and -5e-13 about the bond's own axis.
      CHECK(after.normal_force == tilth_test::approx(before.normal_force).epsilon(1e-8));
      CHECK(after.shear_force.norm() == tilth_test::approx(before.shear_force.norm()).epsilon(1e-5));
      CHECK(std::abs(after.shear_force.dot(after.normal)) < 1e-9 * before.shear_force.norm());
      // The shear force turned with the pair: the same angle about the same axis as the pair.
      const tilth::vec3 axis = omega.normalized();
      const double turned =
          std::atan2(before.shear_force.cross(after.shear_force).dot(axis), before.shear_force.dot(after.shear_force));
      const double expected =
          axis_case == 0 ? std::atan2(before.normal.cross(after.normal).dot(axis), before.normal.dot(after.normal))
                         : 0.5 * pi;
      CHECK(turned == tilth_test::approx(expected).epsilon(1e-3));
    }
  }

  TEST_CASE("a bonded pair vibrates axially at sqrt(S_n A / m*) within 1 %") {
    const double r = 1e-3, density = 1000.0;
    tilth::material_table materials;
    const auto grain = materials.add(tilth::material::from_youngs_modulus("grain", density, 1e7, 0.3));
    materials.set_default_interaction(0.5, 0.3, 0.0);
    tilth::bond_table table(1);
    const auto f = family(1e12, 1e12);
    table.set(0, 0, f);
    const double m = density * 4.0 / 3.0 * pi * r * r * r, m_eff = 0.5 * m;
    const double area = pi * 1.2 * r * 1.2 * r;
    const double omega = std::sqrt(f.normal_stiffness_per_area * area / m_eff);
    const double period = 2 * pi / omega;
    tilth::simulation_settings settings;
    settings.time_step = period / 200.0;
    settings.gravity = tilth::vec3::Zero();
    settings.domain_lower = tilth::vec3::Constant(-0.01);
    settings.domain_upper = tilth::vec3::Constant(0.01);
    tilth::simulation<tilth::hertz_mindlin, tilth::parallel_bonds, tilth::velocity_verlet, tilth::brute_force> sim(
        materials, settings, {}, {}, tilth::parallel_bonds(table, {}));
    const double gap = 2.1 * r;  // physically apart: only the bond acts
    sim.add_sphere({tilth::vec3(0, 0, gap), r, grain, tilth::vec3(0, 0, 1e-3)});
    sim.add_sphere({tilth::vec3(0, 0, 0), r, grain, tilth::vec3(0, 0, -1e-3)});
    double previous = 1.0, first = -1.0, last = -1.0;
    int crossings = 0;
    sim.run(200 * 20, [&](const auto& s) {
      const auto& p = s.particles();
      const double v = p.velocity[0].z() - p.velocity[1].z();
      if (previous > 0.0 && v <= 0.0) {
        const double t = s.time() - s.time_step() * v / (v - previous);
        if (first < 0.0) first = t;
        last = t;
        ++crossings;
      }
      previous = v;
    });
    REQUIRE(sim.bonds().intact_count() == 1);
    REQUIRE(crossings >= 10);
    CHECK((last - first) / (crossings - 1) == tilth_test::approx(period).epsilon(0.01));
    CHECK(sim.stable_time_step() <= sim.bonds().shortest_period() / 10.0);
  }

  TEST_CASE("a bonded chain under its weight deflects as the rigid-link model predicts, within 0.03 %") {
    // The discrete model of the chain: rigid spheres joined at the contact points (midway) by a
    // bending spring S_n I_B (I_B = pi R_B^4 / 4) and a shear spring S_t pi R_B^2. Joint k turns
    // by M_k / (S_n I_B) and slides by V_k / (S_t A) under the weight beyond it; the tip moves by
    // the sum of each turn times its distance to the tip plus each slide. Its continuum limit is
    // Euler-Bernoulli with E I = S_n I_B L0 (within 0.07 % here, the shear slides' share).
    // Released straight, the chain oscillates about its rest shape with the fundamental mode
    // barely damped by the bond dashpots (tuned to the bonds' own periods); the rest deflection
    // is read from one max, the min after it and the max after that, (M1 + 2 m + M2) / 4, which
    // cancels the slow decay to first order, once the higher modes have died out (by 1.8 s: read
    // at 0.6-0.8 s they still shifted it by 0.08 %).
    const double r = 1e-3, density = 1000.0, spacing = 2.0 * r;
    const int spheres = 21;
    for (unsigned sort : {0u, 1u}) {
      CAPTURE(sort);
      tilth::material_table materials;
      const auto grain = materials.add(tilth::material::from_youngs_modulus("grain", density, 1e7, 0.3));
      materials.set_default_interaction(0.5, 0.3, 0.0);
      tilth::bond_table table(1);
      auto f = family(1e12, 1e12);
      f.radius_rule = tilth::bond_radius_rule::absolute;
      f.radius_value = r;
      f.damping_ratio = 0.3;
      table.set(0, 0, f);
      tilth::simulation_settings settings;
      settings.time_step = 2e-6;
      settings.domain_lower = tilth::vec3::Constant(-0.1);
      settings.domain_upper = tilth::vec3::Constant(0.1);
      settings.spatial_sort_interval = sort;
      tilth::simulation<tilth::hertz_mindlin, tilth::parallel_bonds, clamped_verlet,
                        tilth::verlet_list<tilth::linked_cell>>
          sim(materials, settings, {}, tilth::verlet_list<tilth::linked_cell>(2e-4), tilth::parallel_bonds(table, {}));
      for (int k = spheres - 1; k >= 0; --k)
        sim.add_sphere({tilth::vec3(k * spacing, 0, 0), r, grain});  // root added last
      auto& p = sim.particles();
      const std::size_t root = spheres - 1;
      p.inverse_mass[root] = 0.0;  // clamped: no translation, no rotation
      p.inverse_moment_of_inertia[root] = 0.0;
      const double tip_id = 0;
      std::vector<double> tip;  // z every 100 steps from 1.8 s (the higher modes gone) to 2 s
      const std::uint64_t steps = 1000000;
      sim.run(
          steps,
          [&](const auto& s) {
            if (s.step_count() <= 9 * steps / 10) return;
            for (std::size_t i = 0; i < s.particles().size(); ++i)
              if (s.particles().id[i] == tip_id) tip.push_back(s.particles().position[i].z());
          },
          100);
      REQUIRE(sim.bonds().intact_count() == static_cast<std::size_t>(spheres - 1));
      std::vector<std::size_t> maxima, minima;
      for (std::size_t i = 1; i + 1 < tip.size(); ++i) {
        if (tip[i] > tip[i - 1] && tip[i] >= tip[i + 1]) maxima.push_back(i);
        if (tip[i] < tip[i - 1] && tip[i] <= tip[i + 1]) minima.push_back(i);
      }
      REQUIRE(maxima.size() >= 2);
      std::size_t low = 0;
      while (low < minima.size() && minima[low] < maxima[0]) ++low;
      REQUIRE(low < minima.size());
      REQUIRE(minima[low] < maxima[1]);
      const double deflection = -(tip[maxima[0]] + 2.0 * tip[minima[low]] + tip[maxima[1]]) / 4.0;
      const double m = density * 4.0 / 3.0 * pi * r * r * r, weight = m * 9.81;
      const double bending = f.normal_stiffness_per_area * pi * std::pow(r, 4) / 4.0;  // S_n I_B, N m / rad
      const double shear = f.shear_stiffness_per_area * pi * r * r;                    // S_t A, N / m
      const double length = (spheres - 1) * spacing;
      double rigid_link = 0.0, euler_bernoulli = 0.0;
      for (int k = 0; k + 1 < spheres; ++k) {  // joint k between spheres k and k + 1 from the clamp
        const double joint = (k + 0.5) * spacing;
        double moment = 0.0;
        for (int i = k + 1; i < spheres; ++i) moment += weight * (i * spacing - joint);
        rigid_link += moment / bending * (length - joint) + weight * (spheres - 1 - k) / shear;
      }
      for (int k = 1; k < spheres; ++k) {  // point loads at x_k: sum P x^2 (3 L - x) / (6 E I)
        const double x = k * spacing;
        euler_bernoulli += weight * x * x * (3 * length - x) / (6 * bending * spacing);
      }
      MESSAGE("cantilever tip deflection " << deflection << " m; rigid-link model " << rigid_link
                                           << " m; Euler-Bernoulli " << euler_bernoulli << " m");
      CHECK(deflection == tilth_test::approx(rigid_link).epsilon(0.0003));
      CHECK(deflection == tilth_test::approx(euler_bernoulli).epsilon(0.002));
    }
  }

  TEST_CASE("bond time step: refused above the stiffest period / 10, warned below 20 steps") {
    const double r = 1e-3, density = 1000.0;
    tilth::material_table materials;
    const auto grain = materials.add(tilth::material::from_youngs_modulus("grain", density, 1e7, 0.3));
    tilth::bond_table table(1);
    table.set(0, 0, family(1e12, 1e12));
    const double m_eff = 0.5 * density * 4.0 / 3.0 * pi * r * r * r;
    const double axial = 2 * pi * std::sqrt(m_eff / (1e10 * pi * 1.44 * r * r));
    for (double steps_per_period : {5.0, 15.0, 40.0}) {
      CAPTURE(steps_per_period);
      tilth::simulation_settings settings;
      settings.time_step = axial / steps_per_period;
      settings.gravity = tilth::vec3::Zero();
      tilth::simulation<tilth::hertz_mindlin, tilth::parallel_bonds, tilth::velocity_verlet, tilth::brute_force> sim(
          materials, settings, {}, {}, tilth::parallel_bonds(table, {}));
      sim.add_sphere({tilth::vec3(0, 0, 2 * r), r, grain});
      sim.add_sphere({tilth::vec3(0, 0, 0), r, grain});
      if (steps_per_period < 10.0) {
        CHECK_THROWS_AS(sim.run(1), tilth::parameter_error);
        continue;
      }
      sim.run(1);
      CHECK(sim.bonds().shortest_period() <= axial);
      CHECK(sim.bonds().warnings().size() == (steps_per_period < 20.0 ? 1u : 0u));
    }
  }

  TEST_CASE("bond parameters are validated") {
    tilth::bond_table table(2);
    auto bad = family();
    bad.normal_stiffness_per_area = -1.0;
    CHECK_THROWS_AS(table.set(0, 1, bad), tilth::parameter_error);
    bad = family();
    bad.critical_shear_stress = 0.0;
    CHECK_THROWS_AS(table.set(0, 1, bad), tilth::parameter_error);
    bad = family();
    bad.radius_rule = tilth::bond_radius_rule::absolute;
    bad.radius_value = 0.0;
    CHECK_THROWS_AS(table.set(0, 1, bad), tilth::parameter_error);
    bad = family();
    bad.damping_ratio = -0.1;
    CHECK_THROWS_AS(table.set(0, 1, bad), tilth::parameter_error);
    CHECK_THROWS_AS(table.set(0, 2, family()), tilth::parameter_error);
    tilth::bond_settings s;
    s.contact_radius_multiplier = 0.9;
    CHECK_THROWS_AS(tilth::parallel_bonds(table, s), tilth::parameter_error);
    s = {};
    s.formation_time = -1.0;
    CHECK_THROWS_AS(tilth::parallel_bonds(table, s), tilth::parameter_error);
    try {
      table.set(0, 1, [] {
        auto f = family();
        f.critical_normal_stress = -5;
        return f;
      }());
    } catch (const tilth::parameter_error& e) {
      CHECK(std::string(e.what()).find("critical_normal_stress") != std::string::npos);
    }
  }

  TEST_CASE("bonds on 1, 2 and 3 threads give the same bytes, breaks included") {
    // A jittered lattice of 12^3 spheres, bonded to their neighbours (over 4,000 bonds: several
    // chunks of bonds and of spheres), moving at random so that some bonds break along the way.
    struct threaded_rig {  // the BondModel's view of a simulation, with a thread count
      tilth::particle_store p;
      tilth::simulation_settings s;
      double t = 0.0;
      std::uint64_t steps = 0;
      tilth::particle_store& particles() { return p; }
      [[nodiscard]] double time() const { return t; }
      [[nodiscard]] std::uint64_t step_count() const { return steps; }
      [[nodiscard]] double time_step() const { return s.time_step; }
      [[nodiscard]] const tilth::simulation_settings& settings() const { return s; }
    };
    const double r = 1e-3;
    auto run = [&](int threads) {
      tilth::bond_table table(1);
      table.set(0, 0, family(3e5, 1.5e5));
      tilth::bond_settings settings;
      settings.min_steps_per_period = settings.warn_steps_per_period = 1e-300;
      tilth::parallel_bonds bonds(table, settings);
      threaded_rig rig;
      rig.s.time_step = 1e-6;
      rig.s.threads = threads;
      tilth::random_stream random(7);
      for (int z = 0; z < 12; ++z)
        for (int y = 0; y < 12; ++y)
          for (int x = 0; x < 12; ++x) {
            const tilth::vec3 jitter(random.uniform(-1e-5, 1e-5), random.uniform(-1e-5, 1e-5),
                                     random.uniform(-1e-5, 1e-5));
            const auto i = rig.p.add_sphere({2.05 * r * tilth::vec3(x, y, z) + jitter, r, 0}, 1000.0);
            rig.p.velocity[i] =
                tilth::vec3(random.uniform(-0.05, 0.05), random.uniform(-0.05, 0.05), random.uniform(-0.05, 0.05));
            rig.p.angular_velocity[i] =
                tilth::vec3(random.uniform(-50, 50), random.uniform(-50, 50), random.uniform(-50, 50));
          }
      bonds.form_now(rig);
      for (int k = 0; k < 400; ++k) {
        for (std::size_t i = 0; i < rig.p.size(); ++i) {
          rig.p.position[i] += rig.s.time_step * rig.p.velocity[i];
          rig.p.force[i] = rig.p.torque[i] = tilth::vec3::Zero();
        }
        rig.t += rig.s.time_step;
        ++rig.steps;
        bonds.add_forces(rig);
      }
      return std::make_tuple(rig.p.force, rig.p.torque, bonds.bonds(), bonds.break_events().size());
    };
    const auto [force1, torque1, bonds1, breaks1] = run(1);
    REQUIRE(bonds1.size() > 4000);
    MESSAGE(bonds1.size() << " bonds, " << breaks1 << " broken");
    CHECK(breaks1 > 0);
    CHECK(breaks1 < bonds1.size());
    for (int threads : {2, 3}) {
      CAPTURE(threads);
      const auto [force, torque, bonds, breaks] = run(threads);
      CHECK(breaks == breaks1);
      CHECK(std::memcmp(force.data(), force1.data(), force.size() * sizeof force[0]) == 0);
      CHECK(std::memcmp(torque.data(), torque1.data(), torque.size() * sizeof torque[0]) == 0);
      bool same = bonds.size() == bonds1.size();
      for (std::size_t k = 0; same && k < bonds.size(); ++k)
        same = bonds[k].family == bonds1[k].family && bonds[k].normal_force == bonds1[k].normal_force &&
               bonds[k].shear_force == bonds1[k].shear_force && bonds[k].bending_moment == bonds1[k].bending_moment;
      CHECK(same);
    }
  }

}  // TEST_SUITE

TEST_SUITE("validation") {
  TEST_CASE(
      "JKR + bonds: a sphere hanging from a clamped one settles where bond spring and JKR force carry its weight") {
    // Lower sphere j below clamped i, bond formed stress-free at touching (delta = 0). Up is +z.
    // Equilibrium of j: -m g - F_JKR(delta) - k delta = 0, k = S_n A (the bond shortens by delta),
    // F_JKR from the closed forms of docs/physics.md §3.2, solved here by bisection in a.
    const double r = 1e-3, density = 2500.0, youngs = 1e7, poisson = 0.3, gamma = 0.05;
    tilth::material_table materials;
    const auto soil = materials.add(tilth::material::from_youngs_modulus("soil", density, youngs, poisson));
    materials.set_default_interaction(0.3, 0.5, 0.0);
    materials.set_default_cohesion(gamma);
    tilth::bond_table table(1);
    auto f = family(1e12, 1e12);
    f.normal_stiffness_per_area = 1e8;
    f.shear_stiffness_per_area = 4e7;
    f.damping_ratio = 0.5;
    table.set(0, 0, f);
    tilth::simulation_settings settings;
    settings.time_step = 1e-5;
    settings.domain_lower = tilth::vec3::Constant(-0.01);
    settings.domain_upper = tilth::vec3::Constant(0.01);
    tilth::simulation<tilth::hertz_mindlin_jkr, tilth::parallel_bonds, clamped_verlet, tilth::brute_force> sim(
        materials, settings, {}, {}, tilth::parallel_bonds(table, {}));
    sim.add_sphere({tilth::vec3(0, 0, 2 * r), r, soil});
    sim.add_sphere({tilth::vec3(0, 0, 0), r, soil});
    sim.particles().inverse_mass[0] = 0.0;
    sim.particles().inverse_moment_of_inertia[0] = 0.0;
    sim.run(100000);
    REQUIRE(sim.bonds().intact_count() == 1);
    const double delta = 2 * r - (sim.particles().position[0] - sim.particles().position[1]).norm();

    const double m = density * 4.0 / 3.0 * pi * r * r * r, g = 9.81;
    const double R = 0.5 * r, E = youngs / (2.0 * (1.0 - poisson * poisson));
    const double k = f.normal_stiffness_per_area * pi * 1.44 * r * r;
    const auto overlap_of = [&](double a) { return a * a / R - 2.0 * std::sqrt(pi * gamma * a / E); };
    const auto residual = [&](double a) {
      const double jkr = 4.0 * E * a * a * a / (3.0 * R) - 4.0 * std::sqrt(pi * gamma * E * a * a * a);
      return -m * g - jkr - k * overlap_of(a);
    };
    double lo = std::cbrt(pi * gamma * R * R / (4.0 * E)),
           hi = 10.0 * std::cbrt(9.0 * pi * gamma * R * R / E);  // stable branch
    for (int it = 0; it < 200; ++it)
      ((residual(0.5 * (lo + hi)) > 0.0) == (residual(hi) > 0.0) ? hi : lo) = 0.5 * (lo + hi);
    const double expected = overlap_of(0.5 * (lo + hi));
    MESSAGE("hanging overlap " << delta << " m, analytic " << expected << " m");
    CHECK(delta == tilth_test::approx(expected).epsilon(0.005));
  }

}  // TEST_SUITE
