#pragma once
// Linear tangential spring with a Coulomb cap (Cundall and Strack 1979; docs/contact-laws.md
// §linear): F_t = -k_t xi, |F_t| <= mu F_load, xi the total tangential displacement, turned
// each step into the current tangent plane (projected, as mindlin's default) before the
// increment v_t dt is added; when the cap is reached xi is set back to what carries the capped
// force (gross sliding, no energy stored beyond it). No tangential dashpot: the sticking
// contact is elastic. F_load is the normal law's friction_normal_force (its elastic force).
// k_t is one stiffness (N/m) for all pairs, a setting of the part (k_t/k_n = 2/7 gives the
// rolling-without-slip frequency of a solid sphere its normal value, Schaefer et al. 1996).
#include <cmath>

#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct linear_tangential_spring {
  using role = roles::tangential;
  struct history {
    vec3 displacement = vec3::Zero();

    template <class Archive>
    void checkpoint(Archive& a) {
      a(displacement);
    }
  };

  double stiffness = 0.0;  ///< k_t, N/m (>= 0)

  TILTH_INLINE vec3 operator()(const contact_kinematics& k, const pair_parameters& p, const normal_result& n,
                               history& h) const {
    lane_history l = to_lanes(h);
    const lane_vec3 force = evaluate(tilth::to_lanes(k), p, n, l, settings_for_lanes());
    from_lanes(l, h);
    return to_vec3(force);
  }

  using lane_history = lane_vectors<1>;  ///< xi
  static lane_history to_lanes(const history& h) { return {to_lane(h.displacement)}; }
  static void from_lanes(const lane_history& l, history& h) { h.displacement = to_vec3(l[0]); }
  struct lane_settings {
    double stiffness;
  };
  [[nodiscard]] lane_settings settings_for_lanes() const { return {stiffness}; }

  /// Branch-free: both outcomes of the Coulomb test are computed and one is selected.
  TILTH_INLINE static lane_vec3 evaluate(const lane_kinematics& k, const pair_parameters& p, const normal_result& n,
                                         lane_history& h, const lane_settings& s) {
    lane_vec3 xi = h[0];
    xi = xi - dot(xi, k.normal) * k.normal;
    xi = xi + k.tangential_velocity * k.time_step;
    const lane_vec3 elastic = -s.stiffness * xi;
    const double cap = p.static_friction * (n.friction_normal_force > 0.0 ? n.friction_normal_force : 0.0);
    const double elastic_squared = squared_norm(elastic);
    const bool sliding = elastic_squared > cap * cap;
    const lane_vec3 sliding_force = elastic * (cap / std::sqrt(elastic_squared));
    h[0] = select(sliding, sliding_force * (-1.0 / s.stiffness), xi);
    return select(sliding, sliding_force, elastic);
  }
};

}  // namespace tilth
