#pragma once
// The inclined rolling test of a contact's rolling friction (docs/contact-calibration.md §4): a
// body released on an incline rolls out onto the level; the response is the horizontal distance
// its centre of mass travels past the foot of the incline until it comes to rest.
//
// Rest: the centre's speed below rest_speed for rest_time without a break; the distance is taken
// at the end of that quiet window (it has moved at most rest_speed * rest_time within it).
#include <cmath>
#include <optional>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/vec3.hpp"
#include "tilth/scenario/tracked_spheres.hpp"

namespace tilth {

struct rolling_settings {
  double foot = 0.0;               ///< m: the foot of the incline along `direction`
  vec3 direction = vec3::UnitX();  ///< horizontal direction of travel on the level
  double rest_speed = 1e-3;        ///< m/s
  double rest_time = 0.05;         ///< s
  double max_time = 10.0;          ///< s: still moving by then ends the run without a distance
  double sample_interval = 1e-3;   ///< s between looks

  void validate() const {
    check::finite("rolling foot", foot);
    check::finite("rolling direction", direction);
    if (!(direction.norm() > 0.0)) throw parameter_error("rolling direction length", direction.norm(), "(0, inf)");
    check::positive("rolling rest-speed", rest_speed);
    check::positive("rolling rest-time", rest_time);
    check::positive("rolling max-time", max_time);
    check::positive("rolling sample-interval", sample_interval);
  }
};

struct rolling_result {
  std::optional<double> distance;  ///< m past the foot at rest; none: still moving at max_time
  bool crossed_foot = false;       ///< reached the level at all
  double rest_time = 0.0;          ///< s, when the quiet window ended
  double top_speed = 0.0;          ///< m/s
};

/// `watch(time, state)` sees every look (progress, logs).
template <class Simulation, class Watch = void (*)(double, const tracked_state&)>
rolling_result run_rolling(
    Simulation& sim, const tracked_spheres& body, const rolling_settings& s,
    Watch&& watch = [](double, const tracked_state&) {}) {
  s.validate();
  const vec3 along = s.direction.normalized();
  const double dt = sim.time_step();
  const auto every = static_cast<std::uint64_t>(std::max(1.0, std::round(s.sample_interval / dt)));
  const double look = static_cast<double>(every) * dt;
  const auto looks = static_cast<std::uint64_t>(std::ceil(s.max_time / look));
  rolling_result out;
  double quiet = 0.0;
  for (std::uint64_t k = 0; k < looks; ++k) {
    sim.run(every);
    const tracked_state now = body.measure(sim);
    watch(sim.time(), now);
    const double speed = now.velocity.norm();
    if (!std::isfinite(speed) || !std::isfinite(now.position.squaredNorm()))
      throw parameter_error("rolling body state", speed, "finite (the run diverged)");
    out.top_speed = std::max(out.top_speed, speed);
    const double past = now.position.dot(along) - s.foot;
    if (past >= 0.0) out.crossed_foot = true;
    quiet = speed < s.rest_speed ? quiet + look : 0.0;
    if (quiet >= s.rest_time) {
      out.rest_time = sim.time();
      out.distance = std::max(0.0, past);
      return out;
    }
  }
  return out;
}

}  // namespace tilth
