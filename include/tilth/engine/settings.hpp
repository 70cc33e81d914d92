#pragma once
// What a simulation is told at construction (simulation_settings, checked by the engine), and
// the do-nothing observer and stop condition of simulation::run.
#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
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

/// The settings, checked: a bad value throws parameter_error naming it and its valid range.
inline simulation_settings validated_settings(simulation_settings s) {
  check::positive("time_step", s.time_step);
  check::finite("gravity", s.gravity);
  check::finite("domain_lower", s.domain_lower);
  check::finite("domain_upper", s.domain_upper);
  for (int d = 0; d < 3; ++d)
    if (!(s.domain_upper[d] > s.domain_lower[d]))
      throw parameter_error("domain_upper - domain_lower", s.domain_upper[d] - s.domain_lower[d],
                            "(0, inf) on every axis");
  check::in_left_open("rayleigh_fraction_limit", s.rayleigh_fraction_limit, 0.0, 1.0);
  check::positive("hertz_steps_per_contact", s.hertz_steps_per_contact);
  check::in_left_open("runaway_displacement_fraction", s.runaway_displacement_fraction, 0.0, 10.0);
#ifdef _OPENMP
  if (!(s.threads >= 1 && s.threads <= 1024)) throw parameter_error("threads", s.threads, "[1, 1024]");
#else
  if (s.threads != 1) throw parameter_error("threads", s.threads, "[1, 1] (this build has no OpenMP)");
#endif
  return s;
}

}  // namespace tilth
