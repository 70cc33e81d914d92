#pragma once
// Prescribed rigid motion of a wall as functions of time: a translation velocity v(t) and a
// rotation at rate w(t) about an axis through a point that moves with the translation. The
// engine samples both at mid-step, moves the wall by v dt and turns it by w dt, and gives
// contacts the surface velocity v + w axis x (x - axis_point) at the contact point.
#include <functional>

#include "tilth/core/vec3.hpp"

namespace tilth {

struct wall_motion {
  std::function<vec3(double)> velocity;         ///< m/s; empty: no translation
  vec3 axis_point = vec3::Zero();               ///< m, moves with the translation
  vec3 axis = vec3::UnitZ();                    ///< unit rotation axis
  std::function<double(double)> angular_speed;  ///< rad/s about `axis`; empty: no rotation

  [[nodiscard]] bool moves() const { return static_cast<bool>(velocity) || static_cast<bool>(angular_speed); }
  [[nodiscard]] vec3 translation_at(double t) const { return velocity ? velocity(t) : vec3(vec3::Zero()); }
  [[nodiscard]] double rate_at(double t) const { return angular_speed ? angular_speed(t) : 0.0; }
};

}  // namespace tilth
