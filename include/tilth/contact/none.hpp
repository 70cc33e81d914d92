#pragma once
// Null parts for the roles a contact_model leaves out.
#include "tilth/contact/roles.hpp"
#include "tilth/core/inline.hpp"
#include "tilth/core/contact_kinematics.hpp"
#include "tilth/material/pair_parameters.hpp"

namespace tilth {

struct no_tangential {
  using role = roles::tangential;
  struct history {};
  TILTH_INLINE vec3 operator()(const contact_kinematics&, const pair_parameters&, const normal_result&, history&) const {
    return vec3::Zero();
  }
};

struct no_rolling {
  using role = roles::rolling;
  struct history {};
  TILTH_INLINE rolling_torques operator()(const contact_kinematics&, const pair_parameters&, const normal_result&,
                                          history&) const {
    return {};
  }
};

}  // namespace tilth
