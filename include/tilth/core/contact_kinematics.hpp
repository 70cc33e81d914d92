#pragma once
// Contact geometry computed once by the engine and read by every contact law (physics.md §0).
// Laws never compute geometry themselves.
#include "tilth/core/inline.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth {

struct contact_kinematics {
  vec3 normal;                ///< unit normal from j to i (from the wall to the sphere)
  double overlap;             ///< delta = R_i + R_j - |x_i - x_j|, > 0 when the spheres touch
  double effective_radius;    ///< R* (wall: R_i)
  double effective_mass;      ///< m* (wall: m_i)
  double normal_velocity;     ///< (v_i - v_j) . n, negative while approaching
  vec3 tangential_velocity;   ///< tangential relative velocity of the contact points
  double lever_i;             ///< c_i = R_i - delta/2: centre of i to the contact point
  double lever_j;             ///< c_j = R_j - delta/2 (0 for a wall)
  vec3 angular_velocity_i;
  vec3 angular_velocity_j;    ///< zero for a wall
  double moment_of_inertia_i;
  double moment_of_inertia_j; ///< 0 for a wall (no torque is applied to it)
  double time_step;
};

/// Sphere-sphere kinematics, given the centre distance already computed by the pair loop.
/// v_t,c = v_t + n x (c_i w_i + c_j w_j) (physics.md §0).
TILTH_INLINE contact_kinematics make_pair_kinematics(const vec3& normal, double distance, double radius_i,
                                               double radius_j, double inverse_mass_i, double inverse_mass_j,
                                               double inertia_i, double inertia_j,
                                               const vec3& velocity_i, const vec3& velocity_j,
                                               const vec3& omega_i, const vec3& omega_j, double dt) {
  contact_kinematics k;
  k.normal = normal;
  k.overlap = radius_i + radius_j - distance;
  k.effective_radius = radius_i * radius_j / (radius_i + radius_j);
  k.effective_mass = 1.0 / (inverse_mass_i + inverse_mass_j);
  k.lever_i = radius_i - 0.5 * k.overlap;
  k.lever_j = radius_j - 0.5 * k.overlap;
  const vec3 relative = velocity_i - velocity_j;
  k.normal_velocity = relative.dot(normal);
  k.tangential_velocity = relative - k.normal_velocity * normal +
                          normal.cross(k.lever_i * omega_i + k.lever_j * omega_j);
  k.angular_velocity_i = omega_i;
  k.angular_velocity_j = omega_j;
  k.moment_of_inertia_i = inertia_i;
  k.moment_of_inertia_j = inertia_j;
  k.time_step = dt;
  return k;
}

/// Sphere-wall kinematics: the wall is body j with R_j, m_j -> infinity (R* = R_i, m* = m_i).
/// `wall_velocity` is the wall's velocity at the contact point.
TILTH_INLINE contact_kinematics make_wall_kinematics(const vec3& normal, double overlap, double radius,
                                               double mass, double inertia, const vec3& velocity,
                                               const vec3& omega, const vec3& wall_velocity,
                                               double dt) {
  contact_kinematics k;
  k.normal = normal;
  k.overlap = overlap;
  k.effective_radius = radius;
  k.effective_mass = mass;
  k.lever_i = radius - 0.5 * overlap;
  k.lever_j = 0.0;
  const vec3 relative = velocity - wall_velocity;
  k.normal_velocity = relative.dot(normal);
  k.tangential_velocity = relative - k.normal_velocity * normal + normal.cross(k.lever_i * omega);
  k.angular_velocity_i = omega;
  k.angular_velocity_j = vec3::Zero();
  k.moment_of_inertia_i = inertia;
  k.moment_of_inertia_j = 0.0;
  k.time_step = dt;
  return k;
}

}  // namespace tilth
