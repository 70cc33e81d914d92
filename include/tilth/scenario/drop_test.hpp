#pragma once
// The drop test of a contact's restitution (docs/contact-calibration.md §3): a body falls onto a
// surface and rebounds; the tracked point is the body's centre of mass. Its height is measured
// from where it was at first touch: drop = release height above that point, rebound = the
// highest point of the first rebound above it, restitution = sqrt(rebound / drop) (the study's
// definition from the camera's rebound height).
//
// First touch is found from the motion, not the geometry (a soil bin has no flat top): the first
// look at which the centre's acceleration along gravity is less than half of g. With a look every
// step that places it to within one step of fall (v dt). A body that starts moving is released
// from the top of its free flight (height + v^2 / 2g): the same drop without the fall's steps.
#include <cmath>
#include <optional>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/vec3.hpp"
#include "tilth/scenario/tracked_spheres.hpp"

namespace tilth {

struct drop_settings {
  double max_time = 2.0;         ///< s: no rebound apex by then ends the run
  std::uint64_t look_every = 1;  ///< steps between looks

  void validate() const {
    check::positive("drop max-time", max_time);
    if (look_every == 0) throw parameter_error("drop look-every", 0.0, "[1, inf) steps");
  }
};

struct drop_result {
  double drop_height = 0.0;                     ///< m, release to first touch
  double rebound_height = 0.0;                  ///< m, first touch to the first apex (0: no rebound)
  double restitution = 0.0;                     ///< sqrt(rebound / drop)
  std::optional<double> touch_time, apex_time;  ///< s
};

template <class Simulation>
drop_result run_drop(Simulation& sim, const tracked_spheres& body, const drop_settings& s = {}) {
  s.validate();
  const vec3 gravity = sim.settings().gravity;
  const double g = gravity.norm();
  if (!(g > 0.0)) throw parameter_error("gravity", g, "(0, inf) m/s^2: a drop test needs it");
  const vec3 up = -gravity / g;
  const double look = static_cast<double>(s.look_every) * sim.time_step();
  const auto looks = static_cast<std::uint64_t>(std::ceil(s.max_time / look));
  tracked_state previous = body.measure(sim);
  // The release height of a body that starts moving: the apex of its free flight (its height
  // plus v^2 / 2g along gravity), so a run may start just above the surface at the speed of the
  // fall instead of simulating the fall.
  const double start_speed = previous.velocity.dot(up);
  const double release = previous.position.dot(up) + start_speed * start_speed / (2.0 * g);
  drop_result out;
  double touch = 0.0, highest = 0.0;
  bool rising = false;
  for (std::uint64_t k = 0; k < looks; ++k) {
    sim.run(s.look_every);
    const tracked_state now = body.measure(sim);
    if (!std::isfinite(now.position.squaredNorm()))
      throw parameter_error("dropped body position", now.position.norm(), "finite (the run diverged)");
    const double height = now.position.dot(up), speed = now.velocity.dot(up);
    if (!out.touch_time) {
      const double acceleration = (now.velocity - previous.velocity).dot(up) / look;
      if (acceleration > -0.5 * g) {
        out.touch_time = sim.time() - look;
        touch = previous.position.dot(up);
        highest = touch;
      }
    }
    if (out.touch_time) {
      if (speed > 0.0) rising = true;
      highest = std::max(highest, height);
      if (rising && speed <= 0.0) {
        out.apex_time = sim.time();
        break;
      }
    }
    previous = now;
  }
  if (!out.touch_time) return out;  // never landed within max_time
  out.drop_height = release - touch;
  out.rebound_height = out.apex_time ? highest - touch : 0.0;
  out.restitution = out.drop_height > 0.0 ? std::sqrt(std::max(0.0, out.rebound_height) / out.drop_height) : 0.0;
  return out;
}

}  // namespace tilth
