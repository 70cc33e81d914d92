#pragma once
// Mindlin no-slip tangential spring with history and a Coulomb cap (docs/physics.md §1.3):
//   S_t = 8 G* a (a = sqrt(R* delta) for Hertz), F_t = -S_t xi,
//   F_t,d = -2 sqrt(5/6) beta sqrt(S_t m*) v_t (only while sticking, as LIGGGHTS does).
// xi is the total tangential displacement (EDEM/LIGGGHTS form).
//
// History rotation, each step before the increment is added:
//   project (default): remove the normal component of xi, no rescale - EDEM/LIGGGHTS parity,
//     so parameters calibrated in EDEM carry over;
//   project_and_rescale: keep |xi| while projecting (Luding 2008 eq. 17, LAMMPS) so a contact
//     that rolls around a partner keeps its stored elastic energy.
// Coulomb load (docs/physics.md §1.3, "what caps the friction"):
//   elastic_normal (default): mu * F_el (the normal law's friction_normal_force: for JKR
//     its repulsive term, or |F + 2 F_pulloff|). Over one contact the restitution damping impulse
//     integrates to zero, so this gives the rigid-body friction impulse exactly;
//   total_normal_positive: mu * max(F_n, 0);  total_normal_magnitude: mu * |F_n| (LIGGGHTS).
#include <algorithm>
#include <cmath>

#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct mindlin {
  using role = roles::tangential;
  struct history {
    vec3 displacement = vec3::Zero();

    template <class Archive>
    void checkpoint(Archive& a) {
      a(displacement);
    }
  };
  enum class rotation { project, project_and_rescale };
  enum class coulomb_load { elastic_normal, total_normal_positive, total_normal_magnitude };

  rotation history_rotation = rotation::project;
  coulomb_load friction_load = coulomb_load::elastic_normal;

  TILTH_INLINE vec3 operator()(const contact_kinematics& k, const pair_parameters& p, const normal_result& n,
                               history& h) const {
    lane_history l = to_lanes(h);
    const lane_vec3 force = evaluate(tilth::to_lanes(k), p, n, l, settings_for_lanes());
    from_lanes(l, h);
    return to_vec3(force);
  }

  /// The law in lane form (the engine's vectorised pair loop; operator() converts to it), the
  /// settings as numbers. Branch-free: both outcomes of the Coulomb test are computed and one
  /// is selected.
  using lane_history = lane_vectors<1>;  ///< the displacement xi
  static lane_history to_lanes(const history& h) { return {to_lane(h.displacement)}; }
  static void from_lanes(const lane_history& l, history& h) { h.displacement = to_vec3(l[0]); }
  struct lane_settings {
    double rescale_threshold;      ///< 0 with project_and_rescale, +inf without
    double elastic_load_offset;    ///< 0 when the Coulomb load is the law's friction normal force, else -inf
    double total_load_offset;      ///< 0 when it is the total normal force, else -inf
    double magnitude_load_offset;  ///< 0 when it is |F_n|, else -inf
  };
  [[nodiscard]] lane_settings settings_for_lanes() const {
    const bool elastic = friction_load == coulomb_load::elastic_normal;
    return {-offset_unless_off(history_rotation == rotation::project_and_rescale), offset_unless_off(elastic),
            offset_unless_off(!elastic), offset_unless_off(friction_load == coulomb_load::total_normal_magnitude)};
  }

  TILTH_INLINE static lane_vec3 evaluate(const lane_kinematics& k, const pair_parameters& p, const normal_result& n,
                                         lane_history& h, const lane_settings& s) {
    lane_vec3 xi = h[0];
    const double before_squared = squared_norm(xi);
    xi = xi - dot(xi, k.normal) * k.normal;
    // Rescaled with project_and_rescale (else the threshold is +inf) when a length is left.
    const double after_squared = squared_norm(xi);
    xi = xi * (after_squared > s.rescale_threshold ? std::sqrt(before_squared / after_squared) : 1.0);
    xi = xi + k.tangential_velocity * k.time_step;

    const double stiffness = 8.0 * p.effective_shear_modulus * n.contact_radius;
    const lane_vec3 elastic = -stiffness * xi;
    const double cap = p.static_friction * load(n, s);
    const double elastic_squared = squared_norm(elastic);
    // Gross sliding: the force sits on the Coulomb cone, xi is the spring that carries it.
    const bool sliding = elastic_squared > cap * cap;
    const lane_vec3 sliding_force = elastic * (cap / std::sqrt(elastic_squared));
    // Sticking: -2 sqrt(5/6) beta sqrt(S_t m*) v_t with sqrt(S_t m*) = sqrt(8 G*) sqrt(a m*).
    const lane_vec3 sticking_force = elastic - (p.tangential_damping_per_root * n.damping_root) * k.tangential_velocity;
    h[0] = select(sliding, sliding_force * (-1.0 / stiffness), xi);  // one division, not three
    return select(sliding, sliding_force, sticking_force);
  }

 private:
  /// max(F_friction, 0), max(F_n, 0) or max(F_n, -F_n) = |F_n|, by the offsets (offset_unless_off).
  [[nodiscard]] TILTH_INLINE static double load(const normal_result& n, const lane_settings& s) {
    const double positive = std::max(n.friction_normal_force + s.elastic_load_offset, n.force + s.total_load_offset);
    return std::max(std::max(positive, -n.force + s.magnitude_load_offset), 0.0);
  }
};

}  // namespace tilth
