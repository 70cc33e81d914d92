#pragma once
// Null parts for the roles a contact_model leaves out.
#include "tilth/contact/roles.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct no_tangential {
  using role = roles::tangential;
  struct history {};
  TILTH_INLINE vec3 operator()(const contact_kinematics&, const pair_parameters&, const normal_result&,
                               history&) const {
    return vec3::Zero();
  }
  using lane_history = lane_vectors<0>;
  static lane_history to_lanes(const history&) { return {}; }
  static void from_lanes(const lane_history&, history&) {}
  struct lane_settings {};
  [[nodiscard]] lane_settings settings_for_lanes() const { return {}; }
  TILTH_INLINE static lane_vec3 evaluate(const lane_kinematics&, const pair_parameters&, const normal_result&,
                                         lane_history&, const lane_settings&) {
    return {};
  }
};

struct no_rolling {
  using role = roles::rolling;
  struct history {};
  TILTH_INLINE rolling_torques operator()(const contact_kinematics&, const pair_parameters&, const normal_result&,
                                          history&) const {
    return {};
  }
  using lane_history = lane_vectors<0>;
  static lane_history to_lanes(const history&) { return {}; }
  static void from_lanes(const lane_history&, history&) {}
  struct lane_settings {};
  [[nodiscard]] lane_settings settings_for_lanes() const { return {}; }
  TILTH_INLINE static lane_torques evaluate(const lane_kinematics&, const pair_parameters&, const normal_result&,
                                            lane_history&, const lane_settings&) {
    return {};
  }
};

}  // namespace tilth
