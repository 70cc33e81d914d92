#pragma once
// What a simulation is told at construction (simulation_settings, checked by the engine), and
// the do-nothing observer and stop condition of simulation::run.
#include "tilth/core/vec3.hpp"

namespace tilth {

struct simulation_settings {
  double time_step = 0.0;                    ///< s, fixed
  vec3 gravity = vec3(0.0, 0.0, -9.81);      ///< m/s^2
  vec3 domain_lower = vec3::Constant(-1.0);  ///< spheres must stay inside this box (m)
  vec3 domain_upper = vec3::Constant(1.0);
  /// Stable limit = min(rayleigh_fraction_limit * T_R, t_contact / hertz_steps_per_contact), t_contact
  /// the law's contact duration (Hertz: at the impact speed; contact/law_traits.hpp).
  double rayleigh_fraction_limit = 0.4;   ///< EDEM's upper guideline (docs/physics.md §6)
  double hertz_steps_per_contact = 10.0;  ///< EDEM advises >= 6, better 10
  bool allow_unstable_time_step = false;  ///< run even above the stable limit
  /// Runaway check: a sphere moving more than this fraction of the smallest radius in one
  /// step means the integration has lost the contact dynamics.
  double runaway_displacement_fraction = 0.5;
  /// Threads for the force and integration loops (OpenMP builds; 1 otherwise). Results are
  /// reproducible for a given thread count.
  int threads = 1;
  /// Reorder the spheres along a space-filling (Morton) curve of cells every this many
  /// neighbour-list builds, so that neighbours are near in memory (0 = never). Reordering
  /// changes sphere indices; `particle_store::id` stays. History follows the spheres.
  unsigned spatial_sort_interval = 0;
};

/// Observer that does nothing; stop condition that never stops.
struct null_observer {
  template <class S>
  void operator()(const S&) const noexcept {}
};
struct never_stop {
  template <class S>
  bool operator()(const S&) const noexcept {
    return false;
  }
};

}  // namespace tilth
