#pragma once
// The EDEM default law: Hertz-Mindlin (no slip) with type A rolling friction.
#include "tilth/contact/contact_model.hpp"
#include "tilth/contact/normal/hertz.hpp"
#include "tilth/contact/rolling/constant_torque.hpp"
#include "tilth/contact/tangential/mindlin.hpp"

namespace tilth {

using hertz_mindlin = contact_model<hertz, mindlin, constant_torque>;

}  // namespace tilth
