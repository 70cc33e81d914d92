#pragma once
// The linear law of Cundall and Strack (1979): a linear spring-dashpot normal law and a linear
// tangential spring with a Coulomb cap. Both stiffnesses are settings (N/m):
//   tilth::cundall_strack law({normal_stiffness}, {tangential_stiffness});
#include "tilth/contact/contact_model.hpp"
#include "tilth/contact/normal/linear_spring_dashpot.hpp"
#include "tilth/contact/tangential/linear_spring.hpp"

namespace tilth {

using cundall_strack = contact_model<linear_spring_dashpot, linear_tangential_spring>;

}  // namespace tilth
