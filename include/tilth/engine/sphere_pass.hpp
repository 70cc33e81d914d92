#pragma once
// The pass over the spheres of simulation<...>: the integrator's kicks and drift for each free
// sphere, the spin axes and cleared forces for the next evaluation, and the largest squared
// speed (a NaN kept), in one loop whose choices are template arguments.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "tilth/core/particle_store.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth::engine {

/// What one pass does: open a step (kick, drift, spin axes, cleared forces), close one
/// (kick), or close one and open the next.
enum class pass_kind { open, close, close_open };

template <class Integrator>
struct sphere_pass {
  /// The pass over spheres [begin, end). Clump members are skipped (integrate_bodies moves
  /// them). The maximum keeps a NaN, so a diverging sphere cannot hide.
  // Out of line: inlined into its chunk lambda GCC 12 makes the loop a third longer (settle
  // n = 16, callgrind: 1.088e9 instructions inlined, 1.055e9 out of line).
  template <pass_kind Kind, bool Bodies, bool Spin, bool Resisted>
  [[gnu::noinline]] static double range(const motion_arrays s, vec3* const force, vec3* const torque,
                                        double* const rolling_moment, vec3* const spin_axis,
                                        const std::uint32_t* const body, const std::size_t begin, const std::size_t end,
                                        const vec3 g, const double dt) {
    constexpr bool leapfrog = requires { Integrator::kick_drift_after_kick(s, std::size_t{}, g, dt); };
    // The largest squared speed, kept as bits: for non-negative doubles the bit patterns order
    // as the values do and every NaN lies above +inf, so an integer max keeps a NaN without a
    // compare-and-branch chain from one sphere to the next.
    std::uint64_t largest_bits = 0;
    for (std::size_t i = begin; i < end; ++i) {
      if (Bodies && body[i] != no_body) continue;
      if constexpr (Resisted) {
        if constexpr (Kind == pass_kind::close_open && leapfrog) {
          Integrator::kick_drift_after_kick_resisted(s, i, g, dt);
        } else {
          if constexpr (Kind != pass_kind::open) Integrator::kick_resisted(s, i, g, dt);
          if constexpr (Kind != pass_kind::close) Integrator::kick_drift_resisted(s, i, g, dt);
        }
      } else if constexpr (Kind == pass_kind::close_open && leapfrog) {
        Integrator::kick_drift_after_kick(s, i, g, dt);  // both half kicks at once
      } else {
        if constexpr (Kind != pass_kind::open) Integrator::kick(s, i, g, dt);
        if constexpr (Kind != pass_kind::close) Integrator::kick_drift(s, i, g, dt);
      }
      const vec3& v = s.velocity[i];
      largest_bits = std::max(largest_bits, std::bit_cast<std::uint64_t>(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
      if constexpr (Kind != pass_kind::close) {
        if constexpr (Spin) {
          const vec3& w = s.angular_velocity[i];
          const double spin_squared = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
          const double inverse = spin_squared > 0.0 ? 1.0 / std::sqrt(spin_squared) : 0.0;
          for (int c = 0; c < 3; ++c) spin_axis[i][c] = w[c] * inverse;
        }
        for (int c = 0; c < 3; ++c) {
          force[i][c] = 0.0;
          torque[i][c] = 0.0;
        }
        if constexpr (Resisted) rolling_moment[i] = 0.0;
      }
    }
    return std::bit_cast<double>(largest_bits);
  }
};

}  // namespace tilth::engine
