#pragma once
// The engine's spatial sort order: the spheres along a Morton (Z-order) curve of cubic cells,
// so that neighbours are near in memory. Ties (the same cell) keep their order.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "tilth/core/vec3.hpp"

namespace tilth::engine {

/// order[k] = the sphere that goes to place k; cells of edge `cell` from the lowest corner.
inline std::vector<std::uint32_t> morton_order(const std::vector<vec3>& position, double cell_edge) {
  const std::size_t n = position.size();
  std::vector<std::uint32_t> order(n);
  if (n == 0) return order;
  vec3 lo = position[0];
  for (const vec3& x : position) lo = lo.cwiseMin(x);
  const double cell = std::max(cell_edge, 1e-300);
  const auto spread = [](std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const vec3 c = (position[i] - lo) / cell;
    const auto coordinate = [&](int d) { return static_cast<std::uint64_t>(std::min(c[d], 2097151.0)); };
    key[i] = spread(coordinate(0)) | spread(coordinate(1)) << 1 | spread(coordinate(2)) << 2;
  }
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  return order;
}

}  // namespace tilth::engine
