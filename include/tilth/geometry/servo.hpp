#pragma once
// A servo that moves a plane along its normal to hold the normal force (or stress x area) the
// spheres press on it. PI law on the force error e = F_target - F_measured (N):
//   v = clamp(k_p e + k_i integral(e dt), -v_max, v_max),  v > 0 towards the spheres,
// with the integral frozen while the output saturates or the error exceeds integral_band x
// the target (anti-windup: an approach through empty space must not charge it). Gains for a bed of
// stiffness k (N/m) and a wished time constant tau: k_p = 1/(k tau), k_i = k_p / (4 tau)
// (for_stiffness). F_measured is the force the spheres put on the wall, against its normal, seen
// through a first-order filter of time constant force_filter_time (a load cell's): the contact
// dashpots answer the wall's own speed at once, F = F_elastic + c v, so an unfiltered servo with
// k_p c > 1 flips its speed every step (a limit cycle at the step rate, saturated, whose mean sits
// below the target: 0.88 of it in a cohesive soil). for_stiffness filters at tau / 10.
#include <algorithm>
#include <cmath>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"

namespace tilth {

struct servo_control {
  double target_force = 0.0;       ///< N (>= 0), pushed by the spheres against the normal
  double proportional_gain = 0.0;  ///< (m/s)/N
  double integral_gain = 0.0;      ///< (m/s)/(N s)
  double max_speed = 0.0;          ///< m/s
  double integral_band = 0.5;      ///< integrate only while |e| < band x target
  double force_filter_time = 0.0;  ///< s, the measured force's filter (0: none)
  double integral = 0.0;           ///< N s, state
  double filtered_force = 0.0;     ///< N, state
  bool filter_started = false;     ///< state: the filter starts from the first measurement

  template <class Archive>
  void checkpoint(Archive& a) {
    a(target_force, proportional_gain, integral_gain, max_speed, integral_band, force_filter_time, integral,
      filtered_force, filter_started);
  }

  static servo_control for_stiffness(double target_force, double bed_stiffness, double time_constant,
                                     double max_speed) {
    check::positive("servo bed stiffness", bed_stiffness);
    check::positive("servo time constant", time_constant);
    servo_control s;
    s.target_force = target_force;
    s.proportional_gain = 1.0 / (bed_stiffness * time_constant);
    s.integral_gain = s.proportional_gain / (4.0 * time_constant);
    s.max_speed = max_speed;
    s.force_filter_time = 0.1 * time_constant;
    s.validate();
    return s;
  }

  void validate() const {
    check::non_negative("servo target_force", target_force);
    check::non_negative("servo proportional_gain", proportional_gain);
    check::non_negative("servo integral_gain", integral_gain);
    check::positive("servo max_speed", max_speed);
    check::non_negative("servo integral_band", integral_band);
    check::non_negative("servo force_filter_time", force_filter_time);
    if (!(proportional_gain > 0.0 || integral_gain > 0.0))
      throw parameter_error("servo gains", 0.0, "a positive proportional or integral gain");
  }

  /// The wall speed along its normal for this step.
  double update(double measured_force, double dt) {
    if (!filter_started) {
      filtered_force = measured_force;
      filter_started = true;
    } else {
      filtered_force += dt / (force_filter_time + dt) * (measured_force - filtered_force);  // stable for any dt
    }
    const double error = target_force - filtered_force;
    const double unclamped = proportional_gain * error + integral_gain * (integral + error * dt);
    const double v = std::clamp(unclamped, -max_speed, max_speed);
    if (v == unclamped && std::abs(error) < integral_band * target_force) integral += error * dt;  // anti-windup
    return v;
  }
};

}  // namespace tilth
