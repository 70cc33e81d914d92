#pragma once
// The tilting test of a contact's static friction (docs/contact-calibration.md §2): a body rests
// on a base that turns slowly about a horizontal axis; the body slips when it has moved, in the
// base's own (turning) frame, by more than a threshold; the response is the tangent of the
// base's angle at that moment. Coulomb's law puts it at tan(theta) = mu_s for a rigid slider.
//
// Detection lag: past the slip angle theta_c a rigid slider accelerates along the base at
// g (theta - theta_c) / cos(theta_c) (to first order), so it covers the threshold d after the
// base has turned (6 d cos(theta_c) w^2 / g)^(1/3) more; tilt_result::detection_lag reports it,
// and the rate check (half the rate) shows it in the run itself.
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/vec3.hpp"
#include "tilth/geometry/wall_motion.hpp"
#include "tilth/scenario/tracked_spheres.hpp"

namespace tilth {

struct tilt_settings {
  double start_angle = 0.0;  ///< rad: the base's angle as the hold begins
  /// s: when the hold begins (the simulation's clock; a scene prepared first starts later)
  double start_time = 0.0;
  /// rad/s at which the base turns from level to start_angle just before start_time; 0: the
  /// base was built at start_angle. A level bed is prepared level, then turned near the slip.
  double approach_rate = 0.0;
  double hold_time = 0.2;                              ///< s at the start angle (the body comes to rest)
  double rate = 0.5 * std::numbers::pi / 180.0;        ///< rad/s of the tilt
  double max_angle = 60.0 * std::numbers::pi / 180.0;  ///< rad: no slip by then is a result, not an error
  double slip_threshold = 0.5e-3;                      ///< m of the body's centre in the base frame
  double sample_interval = 1e-3;                       ///< s between looks

  void validate() const {
    check::in_closed("tilt start-angle", start_angle, 0.0, 0.5 * std::numbers::pi);
    check::non_negative("tilt start-time", start_time);
    check::non_negative("tilt approach-rate", approach_rate);
    if (approach_rate > 0.0 && start_angle / approach_rate > start_time)
      throw parameter_error("tilt approach-rate", approach_rate,
                            "at least start-angle / start-time (the turn to the start angle begins at t >= 0)");
    check::non_negative("tilt hold-time", hold_time);
    check::positive("tilt rate", rate);
    if (!(max_angle > start_angle && max_angle <= 0.5 * std::numbers::pi))
      throw parameter_error("tilt max-angle", max_angle, "(start-angle, pi/2] rad");
    check::positive("tilt slip-threshold", slip_threshold);
    check::positive("tilt sample-interval", sample_interval);
  }
  /// The base's angle at time t (the tilt starts after the hold).
  [[nodiscard]] double angle_at(double t) const {
    return start_angle + rate * std::max(0.0, t - start_time - hold_time);
  }
};

/// The base's motion for the engine: still during the hold, then turning at the rate.
inline wall_motion tilt_motion(const vec3& axis_point, const vec3& axis, const tilt_settings& s) {
  wall_motion m;
  m.axis_point = axis_point;
  m.axis = axis.normalized();
  const double approach_start = s.approach_rate > 0.0 ? s.start_time - s.start_angle / s.approach_rate : s.start_time;
  m.angular_speed = [approach_start, start = s.start_time, hold = s.hold_time, rate = s.rate,
                     approach = s.approach_rate](double t) {
    if (t < approach_start) return 0.0;
    if (t < start) return approach;
    return t < start + hold ? 0.0 : rate;
  };
  return m;
}

struct tilt_sample {
  double time = 0.0, angle = 0.0;  ///< s, rad
  double displacement = 0.0;       ///< m, of the body's centre in the base frame since the tilt began
};

struct tilt_result {
  std::optional<double> slip_angle;     ///< rad; none: no slip up to max_angle
  std::optional<double> tan_slip;       ///< tan(slip_angle), the response
  std::optional<double> detection_lag;  ///< rad, the rigid-slider estimate at slip_angle
  std::vector<tilt_sample> samples;
};

/// Runs the tilt: the base must have been added with tilt_motion(axis_point, axis, s), the body
/// placed on it (it comes to rest in the hold); the simulation's clock at most s.start_time. The body's displacement is measured in the base frame
/// from the end of the hold.
/// `watch(sample)` sees every look (progress, logs).
template <class Simulation, class Watch = void (*)(const tilt_sample&)>
tilt_result run_tilt(
    Simulation& sim, const tracked_spheres& body, const vec3& axis_point, const vec3& axis, const tilt_settings& s,
    Watch&& watch = [](const tilt_sample&) {}) {
  s.validate();
  check::finite("tilt axis", axis);
  if (!(axis.norm() > 0.0)) throw parameter_error("tilt axis length", axis.norm(), "(0, inf)");
  const vec3 unit = axis.normalized();
  const double dt = sim.time_step();
  const auto every = static_cast<std::uint64_t>(std::max(1.0, std::round(s.sample_interval / dt)));
  // The body's centre turned back by the base's angle since the tilt began: fixed while it sticks.
  auto in_base_frame = [&](double t) {
    const double turned = s.angle_at(t) - s.start_angle;
    return vec3(Eigen::AngleAxisd(-turned, unit) * (body.measure(sim).position - axis_point));
  };
  if (sim.time() > s.start_time + 0.5 * dt)
    throw parameter_error("tilt start-time", s.start_time,
                          "[" + detail::format_number(sim.time()) + ", inf) s: the simulation's clock is past it");
  sim.run(static_cast<std::uint64_t>(std::ceil((s.start_time + s.hold_time - sim.time()) / dt)));
  const vec3 reference = in_base_frame(sim.time());
  tilt_result out;
  const auto max_steps = static_cast<std::uint64_t>(std::ceil((s.max_angle - s.start_angle) / s.rate / dt)) + every;
  for (std::uint64_t done = 0; done < max_steps; done += every) {
    sim.run(every);
    const double t = sim.time();
    const double moved = (in_base_frame(t) - reference).norm();
    out.samples.push_back({t, s.angle_at(t), moved});
    watch(out.samples.back());
    if (!std::isfinite(moved)) throw parameter_error("tilted body position", moved, "finite (the run diverged)");
    if (moved > s.slip_threshold) {
      const double angle = s.angle_at(t);
      out.slip_angle = angle;
      out.tan_slip = std::tan(angle);
      const double g = sim.settings().gravity.norm();
      if (g > 0.0) out.detection_lag = std::cbrt(6.0 * s.slip_threshold * std::cos(angle) * s.rate * s.rate / g);
      break;
    }
    if (s.angle_at(t) >= s.max_angle) break;
  }
  return out;
}

}  // namespace tilth
