#pragma once
// Elastic-plastic spring-dashpot rolling resistance (EPSD; Ai, Chen, Rotter & Ooi 2011,
// Powder Technol. 206:269; EDEM "Type C"; LIGGGHTS `rolling_friction epsd`), docs/physics.md §2.3:
//   d theta_r = w_rel,t dt   (w_rel = w_i - w_j, less its component along n),
//   k_r = 2.25 k_n mu_r^2 R*^2,   M_k <- M_k - k_r d theta_r,   |M_k| <= M_m = mu_r R* F_n,
//   M_d = -C_r w_rel,t while |M_k| < M_m, none at full mobilisation (LIGGGHTS, f = 0),
//   C_r = eta_r 2 sqrt(I_r k_r),  I_r = [1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2)]^-1.
// Choices: k_n is the Hertz secant (4/3) E* a (LIGGGHTS' kn; with JKR, its contact radius);
// F_n in the cap is the normal law's friction_normal_force (F_el for Hertz), as for type A;
// I_i + m_i r_i^2 = 3.5 I_i for a solid sphere; a wall contributes nothing to 1/I_r. The
// spring M_k is kept in the tangent plane (its normal part is removed each step; LIGGGHTS does
// not rotate it at all) and resets when the contact ends. Unlike the constant torque of type A
// it holds a static torque, so a sphere at rest stays at rest and one on a slope below the
// holding angle tan(theta) = mu_r R*/c_i does not creep.
#include <cmath>

#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct epsd {
  using role = roles::rolling;
  struct history {
    vec3 spring_torque = vec3::Zero();  ///< M_k, on i

    template <class Archive>
    void checkpoint(Archive& a) {
      a(spring_torque);
    }
  };

  TILTH_INLINE rolling_torques operator()(const contact_kinematics& k, const pair_parameters& p, const normal_result& n,
                                          history& h) const {
    if (!(p.rolling_friction > 0.0) || !(n.contact_radius > 0.0)) {
      h.spring_torque = vec3::Zero();
      return {};
    }
    vec3 relative = k.angular_velocity_i - k.angular_velocity_j;
    relative -= relative.dot(k.normal) * k.normal;
    const double radius = k.effective_radius;
    const double normal_stiffness = (4.0 / 3.0) * p.effective_youngs_modulus * n.contact_radius;
    const double stiffness = 2.25 * normal_stiffness * p.rolling_friction * p.rolling_friction * radius * radius;
    vec3 spring = h.spring_torque - h.spring_torque.dot(k.normal) * k.normal;
    spring -= (stiffness * k.time_step) * relative;
    const double limit = p.rolling_friction * radius * std::max(n.friction_normal_force, 0.0);
    const double magnitude = spring.norm();
    vec3 torque = spring;
    if (magnitude >= limit) {
      spring = magnitude > 0.0 ? vec3(spring * (limit / magnitude)) : vec3(vec3::Zero());
      torque = spring;  // fully mobilised: no dashpot
    } else if (p.rolling_damping_ratio > 0.0) {
      const double inverse_i = 1.0 / (3.5 * k.moment_of_inertia_i);
      const double inverse_j = k.moment_of_inertia_j > 0.0 ? 1.0 / (3.5 * k.moment_of_inertia_j) : 0.0;
      const double inertia = 1.0 / (inverse_i + inverse_j);
      torque -= (p.rolling_damping_ratio * 2.0 * std::sqrt(inertia * stiffness)) * relative;
    }
    h.spring_torque = spring;
    return {torque, -torque};
  }
};

}  // namespace tilth
