#pragma once
// Mindlin no-slip tangential spring with history and a Coulomb cap (physics.md §1.3):
//   S_t = 8 G* a (a = sqrt(R* delta) for Hertz), F_t = -S_t xi,
//   F_t,d = -2 sqrt(5/6) beta sqrt(S_t m*) v_t (only while sticking, as LIGGGHTS does).
// xi is the total tangential displacement (EDEM/LIGGGHTS form).
//
// History rotation, each step before the increment is added:
//   project (default): remove the normal component of xi, no rescale - EDEM/LIGGGHTS parity,
//     so parameters calibrated in EDEM carry over;
//   project_and_rescale: keep |xi| while projecting (Luding 2008 eq. 17, LAMMPS) so a contact
//     that rolls around a partner keeps its stored elastic energy.
// Coulomb load (physics.md §1.3, "what caps the friction"):
//   elastic_normal (default): mu * F_el (the normal law's friction_normal_force: for JKR
//     its repulsive term, or |F + 2 F_pulloff|). Over one contact the restitution damping impulse
//     integrates to zero, so this gives the rigid-body friction impulse exactly;
//   total_normal_positive: mu * max(F_n, 0);  total_normal_magnitude: mu * |F_n| (LIGGGHTS).
#include <algorithm>
#include <cmath>

#include "tilth/contact/roles.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct mindlin {
  using role = roles::tangential;
  struct history {
    vec3 displacement = vec3::Zero();
  };
  enum class rotation { project, project_and_rescale };
  enum class coulomb_load { elastic_normal, total_normal_positive, total_normal_magnitude };

  rotation history_rotation = rotation::project;
  coulomb_load friction_load = coulomb_load::elastic_normal;

  TILTH_INLINE vec3 operator()(const contact_kinematics& k, const pair_parameters& p, const normal_result& n,
                               history& h) const {
    vec3 xi = h.displacement;
    const double out_of_plane = xi.dot(k.normal);
    if (history_rotation == rotation::project_and_rescale) {
      const double before_squared = xi.squaredNorm();
      xi -= out_of_plane * k.normal;
      const double after_squared = xi.squaredNorm();
      if (after_squared > 0.0) xi *= std::sqrt(before_squared / after_squared);
    } else {
      xi -= out_of_plane * k.normal;
    }
    xi += k.tangential_velocity * k.time_step;

    const double stiffness = 8.0 * p.effective_shear_modulus * n.contact_radius;
    vec3 force = -stiffness * xi;
    const double cap = p.static_friction * load(n);
    const double elastic_squared = force.squaredNorm();
    if (elastic_squared > cap * cap) {
      // Gross sliding: the force sits on the Coulomb cone, xi is the spring that carries it.
      force *= cap / std::sqrt(elastic_squared);
      xi = -force / stiffness;
    } else {
      // -2 sqrt(5/6) beta sqrt(S_t m*) v_t with sqrt(S_t m*) = sqrt(8 G*) sqrt(a m*).
      force -= (p.tangential_damping_per_root * n.damping_root) * k.tangential_velocity;
    }
    h.displacement = xi;
    return force;
  }

 private:
  [[nodiscard]] TILTH_INLINE double load(const normal_result& n) const {
    switch (friction_load) {
      case coulomb_load::total_normal_positive: return std::max(n.force, 0.0);
      case coulomb_load::total_normal_magnitude: return std::abs(n.force);
      case coulomb_load::elastic_normal: break;
    }
    return std::max(n.friction_normal_force, 0.0);
  }
};

}  // namespace tilth
