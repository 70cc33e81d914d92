// The contact-calibration tests' measurements against theory (docs/contact-calibration.md):
// a rigid clump on a rigid base tilted at 0.5 deg/s slips at atan(mu_s) within 0.5 deg through
// run_tilt's slip detector; a sphere dropped on a rigid plate rebounds to e^2 h within 1 %
// through run_drop; a sphere rolling onto the level with type A rolling friction stops
// v0^2 / (2 (5/7) mu_r g) past the foot within 2 % through run_rolling.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "tilth/clump/clump_template.hpp"
#include "tilth/clump/mass_properties.hpp"
#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/geometry/triangle_mesh.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/scenario/drop_test.hpp"
#include "tilth/scenario/rolling_test.hpp"
#include "tilth/scenario/tilt_test.hpp"
#include "tilth/simulation.hpp"

namespace {

using std::numbers::pi;
using tilth::vec3;
using sim_type = tilth::simulation<tilth::hertz_mindlin, tilth::no_bonds, tilth::velocity_verlet, tilth::brute_force>;

constexpr double degree = pi / 180.0;

/// |measured / expected - 1| (doctest's Approx adds an absolute 1 to its scale, too loose for mm).
double relative_error(double measured, double expected) { return std::abs(measured / expected - 1.0); }

tilth::simulation_settings box_settings(double dt) {
  tilth::simulation_settings s;
  s.time_step = dt;
  s.domain_lower = vec3::Constant(-0.3);
  s.domain_upper = vec3::Constant(0.3);
  return s;
}

/// Slip angle of a flat 2 x 3 brick of touching spheres (it cannot roll) on a tilting plate.
/// `approach`: the plate is built level and turned to the start angle at 20 deg/s after 0.1 s
/// (the programs' procedure for a bed prepared level); otherwise it is built at the start angle.
double brick_slip_angle(double friction, double rate, double& lag, bool approach = false) {
  tilth::material_table materials;
  const auto grain = materials.add(tilth::material::from_youngs_modulus("grain", 1000.0, 1e7, 0.3));
  materials.set_default_interaction(0.2, friction, 0.0);
  sim_type sim(materials, box_settings(2e-5));
  tilth::tilt_settings tilt;
  tilt.start_angle = std::atan(friction) - 2.0 * degree;  // start near the slip: the behaviour, not the approach
  tilt.rate = rate;
  if (approach) {
    tilt.approach_rate = 20.0 * degree;
    tilt.start_time = 0.1 + tilt.start_angle / tilt.approach_rate;
  }
  const Eigen::AngleAxisd turn(approach ? 0.0 : tilt.start_angle, vec3::UnitX());
  const vec3 along = turn * vec3::UnitY(), normal = turn * vec3::UnitZ();
  sim.add_mesh(tilth::rectangle_mesh(vec3::Zero(), vec3::UnitX(), along, 0.05, 0.05), grain,
               tilth::tilt_motion(vec3::Zero(), vec3::UnitX(), tilt));
  const double r = 5e-3;
  tilth::clump_template brick{"brick", {}};
  for (double x : {-r, r})
    for (double y : {-2 * r, 0.0, 2 * r}) brick.members.push_back({vec3(x, y, 0), r});
  const auto props = tilth::mass_properties(brick, 1000.0);
  sim.add_clump(brick, props, grain, r * normal, Eigen::Quaterniond(turn));
  const auto body = tilth::tracked_spheres::from(sim.particles());
  const tilth::tilt_result result = tilth::run_tilt(sim, body, vec3::Zero(), vec3::UnitX(), tilt);
  REQUIRE(result.slip_angle.has_value());
  lag = result.detection_lag.value();
  return *result.slip_angle;
}

}  // namespace

TEST_SUITE("validation") {
  TEST_CASE("tilt test: a rigid brick on a rigid plate slips at atan(mu_s) within 0.5 deg, and no sooner") {
    for (double friction : {0.2, 0.35}) {
      CAPTURE(friction);
      double lag = 0.0, half_rate_lag = 0.0;
      const double angle = brick_slip_angle(friction, 0.5 * degree, lag);
      const double slower = brick_slip_angle(friction, 0.25 * degree, half_rate_lag);
      const double coulomb = std::atan(friction);
      MESSAGE("mu_s " << friction << ": slip at " << angle / degree << " deg (0.25 deg/s: " << slower / degree
                      << "), Coulomb " << coulomb / degree << " deg, estimated detection lag " << lag / degree
                      << " deg");
      CHECK(angle > coulomb);  // the brick holds below the friction angle
      CHECK(std::abs(angle - coulomb) < 0.5 * degree);
      // The lag is the slider's own kinematics: the estimate is within a factor of 2 of it.
      CHECK(angle - coulomb < 2.0 * lag);
      CHECK(angle - coulomb > 0.5 * lag);
      CHECK(slower < angle);  // half the rate, less lag
      CHECK(std::abs(slower - angle) < 1.0 * degree);
    }
  }

  TEST_CASE("tilt test: a plate built level and turned to the start angle first gives the same slip angle") {
    for (double friction : {0.2, 0.35}) {
      CAPTURE(friction);
      double lag = 0.0;
      const double angle = brick_slip_angle(friction, 0.5 * degree, lag, true);
      MESSAGE("mu_s " << friction << ": slip at " << angle / degree << " deg after the approach, Coulomb "
                      << std::atan(friction) / degree << " deg");
      CHECK(angle > std::atan(friction));
      CHECK(std::abs(angle - std::atan(friction)) < 0.5 * degree);
    }
  }

  TEST_CASE("drop test: a sphere dropped 200 mm on a rigid plate rebounds to e^2 h within 1 %") {
    for (double restitution : {0.2, 0.5}) {
      CAPTURE(restitution);
      tilth::material_table materials;
      // Stiff, and finely stepped: gravity's impulse over the contact (g t_c against the rebound
      // speed e v) and the explicit dashpot's step error both take from the rebound. At e = 0.2
      // and E = 1e10 (t_c = 6e-5 s at 2 m/s) the rebound height was 1.5 % low at 130 steps a
      // contact and 0.6 % low at 540; at 1e-7 s the contact takes 640 steps.
      const auto ball = materials.add(tilth::material::from_youngs_modulus("ball", 2500.0, 1e10, 0.3));
      materials.set_default_interaction(restitution, 0.0, 0.0);
      sim_type sim(materials, box_settings(1e-7));
      sim.add_wall(tilth::plane::through(vec3(0, 0, -0.25), vec3::UnitZ(), ball));
      const double r = 5e-3, h = 0.2;
      sim.add_sphere({vec3(0, 0, -0.25 + r + h), r, ball});
      const auto result = tilth::run_drop(sim, tilth::tracked_spheres::from(sim.particles()));
      REQUIRE(result.apex_time.has_value());
      MESSAGE("e " << restitution << ": drop " << result.drop_height << " m, rebound " << result.rebound_height
                   << " m, restitution " << result.restitution);
      CHECK(relative_error(result.drop_height, h) < 1e-4);  // first touch found by the motion
      CHECK(relative_error(result.rebound_height, restitution * restitution * h) < 0.01);
    }
  }

  TEST_CASE("drop test: started 2 mm above the plate at the speed of a 200 mm fall, the same drop and rebound") {
    const double restitution = 0.3, r = 5e-3, h = 0.2, gap = 2e-3;
    tilth::material_table materials;
    const auto ball = materials.add(tilth::material::from_youngs_modulus("ball", 2500.0, 1e10, 0.3));
    materials.set_default_interaction(restitution, 0.0, 0.0);
    sim_type sim(materials, box_settings(1e-7));
    sim.add_wall(tilth::plane::through(vec3(0, 0, -0.25), vec3::UnitZ(), ball));
    const double speed = std::sqrt(2.0 * 9.81 * (h - gap));
    sim.add_sphere({vec3(0, 0, -0.25 + r + gap), r, ball, vec3(0, 0, -speed)});
    const auto result = tilth::run_drop(sim, tilth::tracked_spheres::from(sim.particles()));
    REQUIRE(result.apex_time.has_value());
    MESSAGE("drop " << result.drop_height << " m, rebound " << result.rebound_height << " m");
    CHECK(relative_error(result.drop_height, h) < 1e-3);  // the release height from the start's speed
    CHECK(relative_error(result.rebound_height, restitution * restitution * h) < 0.01);
  }

  TEST_CASE("rolling test: a sphere rolling past the foot with type A friction stops v0^2 / (2 (5/7) mu_r g) on") {
    // m dv/dt = -f, I dw/dt = f R - mu_r m g R, v = w R, I = 2/5 m R^2  =>  dv/dt = -(5/7) mu_r g.
    const double radius = 5e-3, density = 7800.0, youngs = 1e9, poisson = 0.3, rolling = 0.05, v0 = 0.3;
    tilth::material_table materials;
    const auto ball = materials.add(tilth::material::from_youngs_modulus("ball", density, youngs, poisson));
    materials.set_default_interaction(0.2, 0.4, rolling);
    tilth::hertz_mindlin law;
    law.rolling().integration = tilth::constant_torque::scheme::implicit;
    sim_type sim(materials, box_settings(1e-6), law);
    sim.add_wall(tilth::plane::through(vec3::Zero(), vec3::UnitZ(), ball));
    const double mass = density * 4.0 / 3.0 * pi * std::pow(radius, 3);
    const double e_star = youngs / (1 - poisson * poisson);
    const double delta = std::pow(3 * mass * 9.81 / (4 * e_star * std::sqrt(radius)), 2.0 / 3.0);
    const double foot = -0.1;
    sim.add_sphere({vec3(foot, 0, radius - delta), radius, ball, vec3(v0, 0, 0),
                    vec3(0, v0 / (radius - 0.5 * delta), 0)});  // rolling: v = w (R - delta/2), the engine's lever
    tilth::rolling_settings s;
    s.foot = foot;
    const auto result = tilth::run_rolling(sim, tilth::tracked_spheres::from(sim.particles()), s);
    REQUIRE(result.distance.has_value());
    const double expected = v0 * v0 / (2.0 * 5.0 / 7.0 * rolling * 9.81);
    MESSAGE("stopped " << *result.distance << " m past the foot at " << result.rest_time << " s; theory " << expected
                       << " m");
    CHECK(result.crossed_foot);
    CHECK(relative_error(*result.distance, expected) < 0.02);
  }
}
