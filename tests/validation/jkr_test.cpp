// JKR cohesion (EDEM convention and the LAMMPS option) against the closed forms of
// docs/physics.md §3 (Johnson, Kendall & Roberts 1971 with w = 2 gamma): zero-load overlap,
// F(0) = -(8/3) pi gamma R*, minimum -3 pi gamma R* at its analytic overlap, release at
// delta_c - each within 0.5 %, sphere-sphere and sphere-wall - and a cohesive sphere settling
// on a plate at the JKR equilibrium overlap under its weight.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "approx.hpp"
#include "tilth/contact/contact_model.hpp"
#include "tilth/contact/normal/hertz.hpp"
#include "tilth/contact/normal/jkr.hpp"
#include "tilth/contact/tangential/mindlin.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/scenario/contact_curve.hpp"
#include "tilth/simulation.hpp"

namespace {

using std::numbers::pi;

struct jkr_case {
  const char* name;
  bool wall;
  double radius, youngs, poisson, gamma;
  [[nodiscard]] double effective_radius() const { return wall ? radius : radius / 2.0; }
  [[nodiscard]] double effective_youngs() const {
    const double one = (1.0 - poisson * poisson) / youngs;
    return 1.0 / (wall ? one : 2.0 * one);
  }
};

const jkr_case cases[] = {{"sphere-sphere", false, 2e-3, 1e7, 0.3, 0.05},
                          {"sphere-wall", true, 2e-3, 1e7, 0.3, 0.05},
                          {"stiff sphere-sphere", false, 5e-4, 5e8, 0.25, 0.2}};

tilth::pair_parameters pair_of(const jkr_case& c) {
  tilth::pair_parameters p = tilth::make_pair_parameters(c.effective_youngs(), 1e6, 1.0, 0.0, 0.0);
  p.surface_energy = c.gamma;
  return p;
}

double force_at(const tilth::jkr& law, const tilth::pair_parameters& p, double radius, double overlap) {
  tilth::contact_kinematics k{};
  k.overlap = overlap;
  k.effective_radius = radius;
  k.effective_mass = 1.0;
  tilth::jkr::history h{true};
  return law(k, p, h).force;
}

/// Bisection for a sign change of f on [lo, hi].
template <class F>
double root(F f, double lo, double hi) {
  const bool rising = f(hi) > f(lo);
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    ((f(mid) > 0.0) == rising ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The stable branch of case c (EDEM convention): the release overlap and the turning point's
/// sqrt(a); overlap(k, n) walks it from the release gap to 1e-4 R, densest near the release.
struct stable_branch {
  double R, E, gamma, release, s_turn;
  explicit stable_branch(const jkr_case& c)
      : R(c.effective_radius()),
        E(c.effective_youngs()),
        gamma(c.gamma),
        release(tilth::jkr{}.release_overlap(pair_of(c), R)),
        s_turn(std::cbrt(0.5 * std::sqrt(pi * c.gamma / E) * R)) {}
  [[nodiscard]] double overlap(int k, int n) const {
    return release + (1e-4 * R - release) * std::pow(static_cast<double>(k) / n, 3.0);
  }
};

/// A JKR-Mindlin scene without gravity: a grain material (0: 2500 kg/m^3, E 1e7 Pa, nu 0.3) and
/// a rigid plate (1) through the origin facing +z; the tests add their sphere.
using plate_simulation = tilth::simulation<tilth::contact_model<tilth::jkr, tilth::mindlin>, tilth::no_bonds,
                                           tilth::velocity_verlet, tilth::brute_force>;
plate_simulation over_plate(double restitution, double gamma, double time_step,
                            tilth::jkr::convention form = tilth::jkr::convention::edem) {
  tilth::material_table materials;
  materials.add(tilth::material::from_youngs_modulus("grain", 2500.0, 1e7, 0.3));
  materials.add(tilth::material::rigid_wall("plate"));
  materials.set_default_interaction(restitution, 0.0, 0.0);
  materials.set_default_cohesion(gamma);
  tilth::simulation_settings settings;
  settings.time_step = time_step;
  settings.gravity = tilth::vec3::Zero();
  plate_simulation::contact_law_type law;
  law.normal().form = form;
  plate_simulation sim(materials, settings, law);
  sim.add_wall(tilth::plane::through(tilth::vec3::Zero(), tilth::vec3::UnitZ(), 1));
  return sim;
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("JKR, EDEM convention: zero-load overlap, F(0), force minimum and release within 0.5 %") {
    for (const auto& c : cases) {
      CAPTURE(c.name);
      const double R = c.effective_radius(), E = c.effective_youngs(), gamma = c.gamma;
      const auto p = pair_of(c);
      const tilth::jkr law;
      // Closed forms (docs/physics.md §3.1-3.2, EDEM gamma).
      const double a0 = std::cbrt(9.0 * pi * gamma * R * R / E);
      const double zero_load_overlap = a0 * a0 / (3.0 * R);
      const double a_min = std::cbrt(9.0 * pi * gamma * R * R / (4.0 * E));
      const double overlap_at_min = a_min * a_min / R - 2.0 * std::sqrt(pi * gamma * a_min / E);
      const double a_c = std::cbrt(9.0 * pi * gamma * R * R / (2.0 * E) * (0.75 - 1.0 / std::sqrt(2.0)));
      const double release = a_c * a_c / R - 2.0 * std::sqrt(pi * gamma * a_c / E);

      const auto f = [&](double d) { return force_at(law, p, R, d); };
      CHECK(f(0.0) == tilth_test::approx(-8.0 / 3.0 * pi * gamma * R).epsilon(0.005));
      CHECK(root(f, 0.0, 10.0 * zero_load_overlap) == tilth_test::approx(zero_load_overlap).epsilon(0.005));
      // The minimum by golden section on [release, 0].
      double lo = release * 0.999, hi = 0.0;
      for (int k = 0; k < 200; ++k) {
        const double m1 = hi - 0.618 * (hi - lo), m2 = lo + 0.618 * (hi - lo);
        (f(m1) < f(m2) ? hi : lo) = f(m1) < f(m2) ? m2 : m1;
      }
      CHECK(f(0.5 * (lo + hi)) == tilth_test::approx(-3.0 * pi * gamma * R).epsilon(0.005));
      CHECK(0.5 * (lo + hi) == tilth_test::approx(overlap_at_min).epsilon(0.005));
      // Attraction just above delta_c, nothing just below, and the law's reach is -delta_c.
      CHECK(f(release * 0.995) < -pi * gamma * R);
      CHECK(f(release * 1.005) == 0.0);
      const double r2 = c.wall ? std::numeric_limits<double>::infinity() : c.radius;
      CHECK(law.interaction_range(p, c.radius, r2) == tilth_test::approx(-release).epsilon(1e-12));

      // The same through the quasi-static curve: the retraction lets go at delta_c.
      tilth::contact_curve_setup s;
      s.wall = c.wall;
      s.radius = c.radius;
      s.youngs_modulus = c.youngs;
      s.poisson_ratio = c.poisson;
      s.surface_energy = gamma;
      s.max_overlap = 5.0 * zero_load_overlap;
      s.points = 20001;
      const auto curve = tilth::contact_curve(s, law);
      double last_attached = 0.0;
      for (const auto& point : curve)
        if (!point.approach && point.normal_force != 0.0) last_attached = point.overlap;
      CHECK(last_attached == tilth_test::approx(release).epsilon(0.005));
    }
  }

  TEST_CASE("JKR contact radius: on the stable branch, inverts delta(a) to round-off, never NaN") {
    const stable_branch b(cases[0]);
    for (int k = 0; k <= 1000; ++k) {
      const double delta = b.overlap(k, 1000);
      const double a = tilth::jkr::contact_radius(delta, b.R, b.E, b.gamma);
      REQUIRE(std::isfinite(a));
      CHECK(a >= b.s_turn * b.s_turn * (1.0 - 1e-12));  // large-a branch
      const double back = a * a / b.R - 2.0 * std::sqrt(pi * b.gamma * a / b.E);
      CHECK(std::abs(back - delta) <= 1e-10 * std::abs(b.release));
    }
  }

  TEST_CASE("JKR contact radius from a warm start (the pair's last root) is the cold start's, to round-off") {
    // The law starts Newton's iteration from the pair's last sqrt(a) (jkr::history::root): left of
    // the root one step crosses to its right (f convex), right of it the iteration is monotone.
    // Starts from 0.3 to 30 times the root, and just right of the turning point, must all give
    // the cold start's root over the whole stable branch, from the release gap to 1e-4 R overlap.
    const stable_branch b(cases[0]);
    double worst = 0.0;
    for (int k = 0; k <= 200; ++k) {
      const double delta = b.overlap(k, 200);
      const double cold = tilth::jkr::contact_root(delta, b.R, b.E, b.gamma);
      for (const double guess :
           {0.3 * cold, 0.9 * cold, 0.999 * cold, 1.001 * cold, 2.0 * cold, 30.0 * cold, 1.0001 * b.s_turn}) {
        const double warm = tilth::jkr::contact_root(delta, b.R, b.E, b.gamma, guess);
        REQUIRE(std::isfinite(warm));
        worst = std::max(worst, std::abs(warm - cold) / cold);
      }
    }
    MESSAGE("largest relative difference of the warm and cold roots " << worst);
    CHECK(worst <= 1e-14);
  }

  TEST_CASE("JKR lane form: operator()'s force to round-off along approach and retraction, or it declines") {
    // The engine's lanes take three Newton steps from the pair's last root and decline when the
    // last one still moved it (or the pair has no root yet); the engine then calls operator().
    // Walked as the engine would, in steps of 1e-5 R and 1e-4 R of overlap from beyond the release
    // gap to 2e-3 R and back, both conventions and caps, with and without surface energy: each
    // step's force, elastic force and friction load equal operator()'s within 1e-11 of the pull-off
    // force (of the force, for Hertz), the contact radius and the histories to 1e-12, and a fine
    // walk declines only where the root moves far in a step.
    for (const jkr_case& c : cases)
      for (const double gamma : {c.gamma, 0.0})
        for (const auto form : {tilth::jkr::convention::edem, tilth::jkr::convention::lammps})
          for (const double step : {1e-5, 1e-4}) {
            CAPTURE(c.name);
            CAPTURE(gamma);
            CAPTURE(static_cast<int>(form));
            CAPTURE(step);
            tilth::jkr law;
            law.form = form;
            law.cap = form == tilth::jkr::convention::lammps ? tilth::jkr::friction_cap::thornton
                                                             : tilth::jkr::friction_cap::repulsive;
            auto p = pair_of(c);
            p.surface_energy = gamma;
            const double R = c.effective_radius();
            const double pulloff = 3.0 * pi * c.gamma * R;
            const auto settings = law.settings_for_lanes();
            tilth::contact_kinematics k{};
            k.effective_radius = R;
            k.effective_mass = 1e-5;
            tilth::jkr::history scalar_history, lane_history;
            const double start = 1.2 * law.release_overlap(pair_of(c), R), top = 2e-3 * R;
            const int n = static_cast<int>(std::ceil((top - start) / (step * R)));
            int declined = 0, evaluated = 0;
            double worst = 0.0;
            for (int i = 0; i <= 2 * n; ++i) {
              const int at = i <= n ? i : 2 * n - i;
              k.overlap = start + (top - start) * at / n;
              k.normal_velocity = i <= n ? -0.01 : 0.01;
              const tilth::normal_result expected = law(k, p, scalar_history);
              auto lanes = tilth::jkr::to_lanes(lane_history);
              const tilth::normal_result got = law.evaluate(tilth::to_lanes(k), p, lanes, settings);
              ++evaluated;
              if (got.declined != 0.0) {  // the engine's fallback: operator() from the untouched history
                ++declined;
                law(k, p, lane_history);
                continue;
              }
              tilth::jkr::from_lanes(lanes, lane_history);
              const double scale =
                  gamma > 0.0 ? pulloff : std::max(std::abs(expected.force), std::abs(expected.elastic_force));
              worst = std::max({worst, std::abs(got.force - expected.force) / (gamma > 0.0 ? pulloff : 1.0),
                                std::abs(got.friction_normal_force - expected.friction_normal_force) /
                                    (gamma > 0.0 ? pulloff : 1.0)});
              CHECK(std::abs(got.force - expected.force) <= 1e-11 * scale);
              CHECK(std::abs(got.elastic_force - expected.elastic_force) <= 1e-11 * scale);
              CHECK(std::abs(got.friction_normal_force - expected.friction_normal_force) <= 1e-11 * scale);
              CHECK(std::abs(got.contact_radius - expected.contact_radius) <= 1e-12 * expected.contact_radius);
              CHECK(lane_history.touched == scalar_history.touched);
              CHECK(std::abs(lane_history.root - scalar_history.root) <= 1e-12 * scalar_history.root);
            }
            MESSAGE(declined << " of " << evaluated << " declined, worst difference " << worst);
            // A new contact has no root (one decline); after it a fine walk declines only next to
            // the turning point near the release gap, where a(delta) is steepest. (At 1e-4 R a step,
            // the whole curve in 30 steps, as in a fast impact, about half the steps decline.)
            if (step <= 1e-5) CHECK(declined <= evaluated / 20);
          }
  }

  TEST_CASE("JKR, LAMMPS convention: no force before touching, release at the force minimum; Thornton cap") {
    const jkr_case& c = cases[1];
    const double R = c.effective_radius(), E = c.effective_youngs(), gamma = c.gamma;
    tilth::jkr law;
    law.form = tilth::jkr::convention::lammps;
    law.cap = tilth::jkr::friction_cap::thornton;
    const auto p = pair_of(c);
    const double a_min = std::cbrt(9.0 * pi * gamma * R * R / (4.0 * E));
    const double overlap_at_min = a_min * a_min / R - 2.0 * std::sqrt(pi * gamma * a_min / E);
    // delta_po = cbrt(3 pi^2 / 16) (R gamma^2 / E^2)^{1/3} (LAMMPS source constant 1.2277).
    CHECK(-overlap_at_min ==
          tilth_test::approx(std::cbrt(3.0 * pi * pi / 16.0) * std::cbrt(R * gamma * gamma / (E * E))).epsilon(1e-9));
    tilth::contact_curve_setup s;
    s.wall = true;
    s.radius = c.radius;
    s.youngs_modulus = c.youngs;
    s.poisson_ratio = c.poisson;
    s.surface_energy = gamma;
    s.max_overlap = 1e-5;
    s.start_gap = 2e-6;
    s.points = 20001;
    const auto curve = tilth::contact_curve(s, law);
    double first_attached = 1.0, last_attached = 0.0, approach_min = 0.0;
    for (const auto& point : curve) {
      if (point.approach && point.normal_force != 0.0 && first_attached == 1.0) first_attached = point.overlap;
      if (point.approach) approach_min = std::min(approach_min, point.normal_force);
      if (!point.approach && point.normal_force != 0.0) last_attached = point.overlap;
    }
    CHECK(first_attached >= 0.0);
    CHECK(first_attached < 2e-9);
    CHECK(approach_min == tilth_test::approx(-8.0 / 3.0 * pi * gamma * R).epsilon(0.005));  // the jump on touching
    CHECK(last_attached == tilth_test::approx(overlap_at_min).epsilon(0.005));
    // Thornton: the friction load is |F + 2 x 3 pi gamma R|.
    tilth::contact_kinematics k{};
    k.overlap = 0.0;
    k.effective_radius = R;
    k.effective_mass = 1.0;
    tilth::jkr::history h{true};
    const auto n = law(k, p, h);
    CHECK(n.friction_normal_force == tilth_test::approx(std::abs(n.elastic_force + 6.0 * pi * gamma * R)));
  }

  TEST_CASE("JKR with zero surface energy is Hertz") {
    const jkr_case& c = cases[0];
    auto p = pair_of(c);
    p.surface_energy = 0.0;
    tilth::contact_kinematics k{};
    k.effective_radius = c.effective_radius();
    k.effective_mass = 1e-5;
    k.normal_velocity = -0.1;
    for (double delta : {-1e-6, 0.0, 1e-7, 1e-5}) {
      k.overlap = delta;
      tilth::jkr::history hj;
      tilth::hertz::history hh;
      const auto a = tilth::jkr{}(k, p, hj);
      const auto b = delta > 0.0 ? tilth::hertz{}(k, p, hh) : tilth::normal_result{};
      CHECK(a.force == b.force);
      CHECK(a.contact_radius == b.contact_radius);
    }
  }

  TEST_CASE("a cohesive sphere resting on a plate settles at the JKR equilibrium overlap under its weight") {
    using law_type = tilth::contact_model<tilth::jkr, tilth::mindlin>;
    const double radius = 1e-3, density = 2500.0, youngs = 1e7, poisson = 0.3, gamma = 0.01;
    for (int wall_is_rigid = 0; wall_is_rigid < 2; ++wall_is_rigid) {
      CAPTURE(wall_is_rigid);
      tilth::material_table materials;
      const auto grain = materials.add(tilth::material::from_youngs_modulus("grain", density, youngs, poisson));
      const auto plate =
          materials.add(wall_is_rigid ? tilth::material::rigid_wall("plate")
                                      : tilth::material::from_youngs_modulus("plate", 7800.0, 2e11, 0.3));
      materials.set_default_interaction(0.2, 0.5, 0.0);
      materials.set_default_cohesion(gamma);
      tilth::simulation_settings settings;
      settings.time_step = 2e-6;
      settings.domain_lower = tilth::vec3::Constant(-0.01);
      settings.domain_upper = tilth::vec3::Constant(0.01);
      tilth::simulation<law_type, tilth::no_bonds, tilth::velocity_verlet, tilth::brute_force> sim(materials, settings);
      sim.add_sphere({tilth::vec3(0, 0, radius + 2e-7), radius, grain});  // a small gap: JKR pulls it in
      sim.add_wall(tilth::plane::through(tilth::vec3::Zero(), tilth::vec3::UnitZ(), plate));
      sim.run(40000);
      const double mass = density * 4.0 / 3.0 * pi * radius * radius * radius;
      const double E = 1.0 / ((1.0 - poisson * poisson) / youngs + (wall_is_rigid ? 0.0 : (1.0 - 0.09) / 2e11));
      const double R = radius, w = 2.0 * gamma, F = mass * 9.81;
      // Load form (docs/physics.md §3.1): a^3 = (3R/(4E*)) [F + 3 pi w R + sqrt(6 pi w R F + (3 pi w R)^2)].
      const double a =
          std::cbrt(3.0 * R / (4.0 * E) *
                    (F + 3.0 * pi * w * R + std::sqrt(6.0 * pi * w * R * F + std::pow(3.0 * pi * w * R, 2))));
      const double equilibrium = a * a / R - 2.0 * std::sqrt(pi * gamma * a / E);
      const double overlap = radius - sim.particles().position[0].z();
      CHECK(overlap == tilth_test::approx(equilibrium).epsilon(0.005));
      CHECK(sim.kinetic_energy() < 1e-6 * F * equilibrium);
    }
  }

}  // TEST_SUITE

TEST_SUITE("validation") {
  TEST_CASE("JKR with zero surface energy in motion: no pull on the approach, Hertz's restitution after") {
    // gamma = 0 started where the behaviour happens: a sphere moving onto a plate. On the approach
    // nothing may pull it (its speed stays the launch speed to the last bit until it touches), and
    // it must leave at the restitution Hertz-Mindlin's dashpot is made for (e = 0.9, within 1 %).
    const double radius = 1e-3, speed = 0.1, restitution = 0.9;
    auto sim = over_plate(restitution, 0.0, 1e-7);
    sim.add_sphere({tilth::vec3(0, 0, 1.1 * radius), radius, 0, tilth::vec3(0, 0, -speed)});
    bool touched = false, approach_exact = true;
    sim.run(40000, [&](const auto& s) {
      const auto& p = s.particles();
      const bool touching = p.position[0].z() < radius;
      touched = touched || touching;
      if (!touched) approach_exact = approach_exact && p.velocity[0].z() == -speed;
    });
    REQUIRE(touched);
    CHECK(approach_exact);
    const double after = sim.particles().velocity[0].z();
    REQUIRE(sim.particles().position[0].z() > radius);  // it left the plate
    CHECK(after / speed == tilth_test::approx(restitution).epsilon(0.01));
  }

  TEST_CASE("JKR hysteresis: an impact loses the loop's area, zero in EDEM's form, the tail in LAMMPS'") {
    // Without damping (e = 1) the force depends on the overlap alone, so what an impact loses is
    // the area of the loop it runs. EDEM's form takes the same curve in and out (attraction from
    // the release gap on the approach too): no loss. LAMMPS' form meets no force until touching
    // and lets go at the force minimum, so it loses the work of the attraction between there and
    // delta = 0 on the way out: W = int_{a_po}^{a_0} -F(a) delta'(a) da on the JKR curve, with
    // a_0^3 = 4 pi gamma R*^2 / E* (delta = 0) and a_po^3 = (9/4) pi gamma R*^2 / E* (the force
    // minimum) - integrated here by Simpson's rule, apart from the law's root finding. Both within
    // 1 % of W (of the loss, for LAMMPS; of W itself, for EDEM's zero).
    const double radius = 1e-3, density = 2500.0, youngs = 1e7, poisson = 0.3;  // over_plate's grain
    const double gamma = 0.05, speed = 0.01;
    const double e_star = youngs / (1.0 - poisson * poisson), r_star = radius;
    const double force_scale = std::sqrt(pi * gamma * e_star);
    const auto force = [&](double a) {
      return 4.0 * e_star / (3.0 * r_star) * a * a * a - 4.0 * force_scale * std::pow(a, 1.5);
    };
    const auto slope = [&](double a) { return 2.0 * a / r_star - std::sqrt(pi * gamma / e_star) / std::sqrt(a); };
    const double a0 = std::cbrt(4.0 * pi * gamma * r_star * r_star / e_star);
    const double a_po = std::cbrt(2.25 * pi * gamma * r_star * r_star / e_star);
    double loop = 0.0;
    const int n = 20000;
    for (int k = 0; k <= n; ++k) {
      const double a = a_po + (a0 - a_po) * k / n;
      loop += (k == 0 || k == n ? 1.0 : (k % 2 ? 4.0 : 2.0)) * -force(a) * slope(a);
    }
    loop *= (a0 - a_po) / (3.0 * n);
    const double mass = density * 4.0 / 3.0 * pi * radius * radius * radius;
    REQUIRE(0.5 * mass * speed * speed > 2.0 * loop);  // it gets away
    for (const auto form : {tilth::jkr::convention::edem, tilth::jkr::convention::lammps}) {
      CAPTURE(static_cast<int>(form));
      auto sim = over_plate(1.0, gamma, 2e-8, form);
      sim.add_sphere({tilth::vec3(0, 0, radius + 2e-6), radius, 0, tilth::vec3(0, 0, -speed)});
      const double before = sim.kinetic_energy();
      sim.run(400000);  // in, out and 2e-6 m away: the contact lasts about 2 ms
      REQUIRE(sim.particles().velocity[0].z() > 0.0);
      REQUIRE(sim.particles().position[0].z() > radius + 1e-6);
      const double lost = before - sim.kinetic_energy();
      MESSAGE("energy lost " << lost << " J, the loop's tail " << loop << " J");
      if (form == tilth::jkr::convention::edem)
        CHECK(std::abs(lost) < 0.01 * loop);
      else
        CHECK(lost == tilth_test::approx(loop).epsilon(0.01));
    }
  }

  TEST_CASE("JKR time step: the capture speed bounds the snap-in speed and shortens the stable step") {
    const double radius = 1e-3, density = 2500.0;  // over_plate's grain
    for (double gamma : {0.0, 0.05}) {
      CAPTURE(gamma);
      auto sim = over_plate(0.9, gamma, 1e-7);
      const tilth::jkr law;
      const auto pp = sim.pair(0, 1);
      const double gap = -law.release_overlap(pp, radius);
      sim.add_sphere({tilth::vec3(0, 0, radius + 0.999 * gap), radius, 0});  // inside the reach, at rest
      const double at_rest = sim.stable_time_step();
      double fastest = 0.0;
      sim.run(20000, [&](const auto& s) { fastest = std::max(fastest, s.particles().velocity[0].norm()); });
      const double mass = density * 4.0 / 3.0 * pi * radius * radius * radius;
      if (gamma == 0.0) {
        CHECK(fastest == 0.0);  // no reach: nothing pulls it in (the approach below shows it moving)
        CHECK(std::isinf(tilth::jkr{}.capture_speed(pp, radius, mass)) == false);
      } else {
        const double bound = law.capture_speed(pp, radius, mass);
        MESSAGE("snap-in speed " << fastest << " m/s, capture-speed bound " << bound << " m/s");
        CHECK(fastest > 0.2 * bound);  // a useful bound, not a loose one
        CHECK(fastest <= bound);
        CHECK(std::isfinite(at_rest));  // a sphere at rest still gets a contact-time limit
      }
    }
  }

}  // TEST_SUITE
