#pragma once
// Unit-checked sphere and time-step builders.
#include <boost/units/quantity.hpp>
#include <boost/units/systems/si/length.hpp>
#include <boost/units/systems/si/time.hpp>
#include <boost/units/systems/si/velocity.hpp>

#include "tilth/core/particle_store.hpp"

namespace tilth::units {

using length = boost::units::quantity<boost::units::si::length>;
using time = boost::units::quantity<boost::units::si::time>;
using speed = boost::units::quantity<boost::units::si::velocity>;

inline vec3 position(length x, length y, length z) { return {x.value(), y.value(), z.value()}; }
inline vec3 velocity(speed x, speed y, speed z) { return {x.value(), y.value(), z.value()}; }

inline sphere_spec sphere(const vec3& position_m, length radius, material_id material,
                          const vec3& velocity_m_s = vec3::Zero()) {
  return sphere_spec{position_m, radius.value(), material, velocity_m_s, vec3::Zero()};
}

inline double seconds(time t) { return t.value(); }

}  // namespace tilth::units
