#pragma once
// Velocity Verlet for the translation and rotation of free spheres (second order):
//   v += dt/2 (F/m + g); w += dt/2 T/I; x += dt v; forces at the new x; v, w second half kick.
// Velocity-dependent forces see the half-step velocity, as in LIGGGHTS nve/sphere.
//
// Integrator concept: `static constexpr int order`, and the two per-sphere halves of a step,
// `kick_drift(store, i, g, dt)` (before the forces) and `kick(store, i, g, dt)` (after).
// The engine, not the integrator, runs the loops: it fuses the closing kick of one step with
// the opening kick-drift of the next into one pass over memory when nobody observes the
// state in between (the arithmetic is the same either way, so results do not depend on it).
#include "tilth/core/inline.hpp"
#include "tilth/core/particle_store.hpp"

namespace tilth {

struct velocity_verlet {
  static constexpr int order = 2;

  TILTH_INLINE static void kick_drift(particle_store& p, std::size_t i, const vec3& g, double dt) {
    const double half = 0.5 * dt;
    p.velocity[i] += half * (p.inverse_mass[i] * p.force[i] + g);
    p.angular_velocity[i] += (half * p.inverse_moment_of_inertia[i]) * p.torque[i];
    p.position[i] += dt * p.velocity[i];
  }

  TILTH_INLINE static void kick(particle_store& p, std::size_t i, const vec3& g, double dt) {
    const double half = 0.5 * dt;
    p.velocity[i] += half * (p.inverse_mass[i] * p.force[i] + g);
    p.angular_velocity[i] += (half * p.inverse_moment_of_inertia[i]) * p.torque[i];
  }
};

}  // namespace tilth
