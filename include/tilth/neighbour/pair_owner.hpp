#pragma once
// Which sphere of a pair holds it in a half list: the larger one, ties broken by stable id.
// Then a sphere only ever searches for partners no larger than itself, so its search reach is
// 2 R_i + margin: small spheres scan few cells even beside much larger ones (1:6 and beyond).
// The rule uses ids, not indices, so the orientation of a pair (and of its history) survives
// reordering of the particle store.
#include <cstdint>

namespace tilth {

inline bool owns_pair(double radius_i, std::uint32_t id_i, double radius_j, std::uint32_t id_j) noexcept {
  return radius_i > radius_j || (radius_i == radius_j && id_i < id_j);
}

}  // namespace tilth
