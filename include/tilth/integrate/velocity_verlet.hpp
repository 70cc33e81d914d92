#pragma once
// Velocity Verlet for the translation and rotation of free spheres (second order):
//   v += dt/2 (F/m + g); w += dt/2 T/I; x += dt v; forces at the new x; v, w second half kick.
// Velocity-dependent forces see the half-step velocity, as in LIGGGHTS nve/sphere.
//
// Integrator concept: `static constexpr int order`, `double do_step(System&, double dt)`
// returning the largest squared speed after the step (the engine's runaway check). System
// provides particles(), gravity(), advance_geometry(dt) and compute_forces().
#include <algorithm>

#include "tilth/core/particle_store.hpp"

namespace tilth {

struct velocity_verlet {
  static constexpr int order = 2;

  template <class System>
  static double do_step(System& system, double dt) {
    particle_store& p = system.particles();
    const vec3 g = system.gravity();
    const double half = 0.5 * dt;
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i) {
      p.velocity[i] += half * (p.force[i] / p.mass[i] + g);
      p.angular_velocity[i] += (half / p.moment_of_inertia[i]) * p.torque[i];
      p.position[i] += dt * p.velocity[i];
    }
    system.advance_geometry(dt);
    system.compute_forces();
    double max_speed_squared = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      p.velocity[i] += half * (p.force[i] / p.mass[i] + g);
      p.angular_velocity[i] += (half / p.moment_of_inertia[i]) * p.torque[i];
      // Written so that NaN propagates into the maximum (std::max would drop it).
      const double s = p.velocity[i].squaredNorm();
      max_speed_squared = (s > max_speed_squared || s != s) ? s : max_speed_squared;
    }
    return max_speed_squared;
  }
};

}  // namespace tilth
