#pragma once
// One two-body impact through the full engine (the tilth-impact program and the validation
// tests both run this): sphere 1 hits sphere 2 (at rest) or a wall.
//
// Frame: the contact normal at first touch is +z (from the target to sphere 1); sphere 1
// moves with velocity V (sin theta, 0, -cos theta). The spin axis is t x n = -y (t = +x the
// tangential direction of approach, n = +z), so a positive spin is backspin relative to the
// tangential motion and the rigid-body rebound spin of a sliding impact is
// -5 mu (1 + e) V cos(theta) / (2 R).
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/integrate/time_step.hpp"
#include "tilth/material/material_table.hpp"
#include "tilth/neighbour/brute_force.hpp"
#include "tilth/simulation.hpp"

namespace tilth {

struct impact_setup {
  enum class target_kind { sphere, wall };
  target_kind target = target_kind::sphere;
  double radius = 0.0, density = 0.0, youngs_modulus = 0.0, poisson_ratio = 0.0;
  std::optional<double> radius2, density2, youngs_modulus2, poisson_ratio2;  ///< default: sphere 1's
  std::optional<double> wall_youngs_modulus;                                 ///< omitted: a rigid wall
  double wall_poisson_ratio = 0.3;
  double speed = 0.0;      ///< m/s
  double angle_deg = 0.0;  ///< incidence angle from the normal, [0, 90)
  double spin = 0.0;       ///< rad/s about t x n
  double restitution = 1.0;
  double friction = 0.0;
  double rolling_friction = 0.0;
  std::optional<double> time_step;  ///< default: elastic Hertz contact time / 1000
};

struct impact_result {
  double contact_duration = 0.0;                 ///< s, first touch to separation (interpolated between steps)
  double max_normal_force = 0.0;                 ///< N
  double max_overlap = 0.0;                      ///< m
  double normal_restitution = 0.0;               ///< -(relative normal velocity after)/(before)
  std::optional<double> tangential_restitution;  ///< sphere 1 centre, after/before; none head-on
  double rebound_angle_deg = 0.0;                ///< sphere 1 centre velocity after impact, from the normal
  double angular_velocity_after = 0.0;           ///< sphere 1, rad/s about t x n
  double time_step = 0.0;
  std::uint64_t steps = 0;
};

inline impact_result run_impact(const impact_setup& in) {
  check::positive("radius", in.radius);
  check::positive("density", in.density);
  check::positive("youngs-modulus", in.youngs_modulus);
  check::in_open("poisson", in.poisson_ratio, -1.0, 0.5);
  check::positive("speed", in.speed);
  if (!(in.angle_deg >= 0.0 && in.angle_deg < 90.0)) throw parameter_error("angle", in.angle_deg, "[0, 90) degrees");
  check::finite("spin", in.spin);
  const bool wall = in.target == impact_setup::target_kind::wall;

  material_table materials;
  const material_id m1 =
      materials.add(material::from_youngs_modulus("sphere1", in.density, in.youngs_modulus, in.poisson_ratio));
  const material_id m2 = materials.add(material::from_youngs_modulus("sphere2", in.density2.value_or(in.density),
                                                                     in.youngs_modulus2.value_or(in.youngs_modulus),
                                                                     in.poisson_ratio2.value_or(in.poisson_ratio)));
  const material_id mw =
      materials.add(in.wall_youngs_modulus
                        ? material::from_youngs_modulus("wall", 1.0, *in.wall_youngs_modulus, in.wall_poisson_ratio)
                        : material::rigid_wall("wall"));
  materials.set_default_interaction(in.restitution, in.friction, in.rolling_friction);
  const double r1 = in.radius;
  const double r2 = wall ? 0.0 : check::positive("radius2", in.radius2.value_or(in.radius));

  const double theta = in.angle_deg * std::numbers::pi / 180.0;
  const double normal_speed = in.speed * std::cos(theta);
  const vec3 velocity(in.speed * std::sin(theta), 0.0, -normal_speed);
  const vec3 spin_axis = vec3::UnitX().cross(vec3::UnitZ());  // t x n = -y

  // The elastic Hertz contact time at the normal speed sets the default step.
  const double mass1 = in.density * 4.0 / 3.0 * std::numbers::pi * r1 * r1 * r1;
  const double mass2 = wall ? 0.0 : in.density2.value_or(in.density) * 4.0 / 3.0 * std::numbers::pi * r2 * r2 * r2;
  const double m_eff = wall ? mass1 : mass1 * mass2 / (mass1 + mass2);
  const double r_eff = wall ? r1 : r1 * r2 / (r1 + r2);
  const double e_eff = materials.resolve(m1, wall ? mw : m2).effective_youngs_modulus;
  const double hertz_time = hertz_contact_time(m_eff, r_eff, e_eff, normal_speed);
  const double dt = in.time_step ? check::positive("dt", *in.time_step) : hertz_time / 1000.0;

  // Start 20 steps of approach away, placed so that first touch happens with normal +z.
  const double gap = 20.0 * dt * normal_speed;
  const double approach_time = gap / normal_speed;
  const vec3 touch_position(0.0, 0.0, r1 + r2);
  const double extent = 10.0 * (r1 + r2) + 4.0 * in.speed * hertz_time + gap;

  simulation_settings settings;
  settings.time_step = dt;
  settings.gravity = vec3::Zero();
  settings.domain_lower = vec3::Constant(-extent);
  settings.domain_upper = vec3::Constant(extent);
  using law = hertz_mindlin;
  simulation<law, no_bonds, velocity_verlet, brute_force> sim(materials, settings);
  sim.add_sphere({touch_position - approach_time * velocity, r1, m1, velocity, in.spin * spin_axis});
  if (wall)
    sim.add_wall(plane::through(vec3::Zero(), vec3::UnitZ(), mw));
  else
    sim.add_sphere({vec3::Zero(), r2, m2, vec3::Zero(), vec3::Zero()});

  const auto overlap = [&](const auto& s) {
    const auto& p = s.particles();
    return wall ? r1 - p.position[0].z() : r1 + r2 - (p.position[0] - p.position[1]).norm();
  };
  const auto relative_normal_velocity = [&](const auto& s) {
    const auto& p = s.particles();
    if (wall) return p.velocity[0].z();
    const vec3 n = (p.position[0] - p.position[1]).normalized();
    return (p.velocity[0] - p.velocity[1]).dot(n);
  };
  const double normal_velocity_before = relative_normal_velocity(sim);

  impact_result out;
  out.time_step = dt;
  bool touched = false, separated = false;
  double start = 0.0, previous_overlap = overlap(sim), previous_time = 0.0;
  const std::uint64_t max_steps = 20 + static_cast<std::uint64_t>(100.0 * hertz_time / dt);
  auto observe = [&](const auto& s) {
    const double delta = overlap(s);
    if (!touched && delta > 0.0) {
      touched = true;
      start = previous_time + s.time_step() * previous_overlap / (previous_overlap - delta);
    }
    if (touched && delta > 0.0) {
      out.max_overlap = std::max(out.max_overlap, delta);
      const auto& p = s.particles();
      const vec3 n = wall ? vec3::UnitZ() : vec3((p.position[0] - p.position[1]).normalized());
      out.max_normal_force = std::max(out.max_normal_force, p.force[0].dot(n));
    }
    if (touched && delta <= 0.0) {
      separated = true;
      const double end = previous_time + s.time_step() * previous_overlap / (previous_overlap - delta);
      out.contact_duration = end - start;
    }
    previous_overlap = delta;
    previous_time = s.time();
  };
  out.steps = sim.run(max_steps, observe, 1, [&](const auto&) { return separated; });
  if (!separated)
    throw std::runtime_error("impact: the bodies did not separate within " + std::to_string(max_steps) + " steps");

  const auto& p = sim.particles();
  out.normal_restitution = -relative_normal_velocity(sim) / normal_velocity_before;
  const vec3 v_after = p.velocity[0];
  if (in.angle_deg > 0.0) out.tangential_restitution = v_after.x() / velocity.x();
  out.rebound_angle_deg = std::atan2(std::hypot(v_after.x(), v_after.y()), v_after.z()) * 180.0 / std::numbers::pi;
  out.angular_velocity_after = p.angular_velocity[0].dot(spin_axis);
  return out;
}

}  // namespace tilth
