#pragma once
// O(N^2) pair search: the test oracle for the other searches. Rebuilds every step.
#include "tilth/core/particle_store.hpp"
#include "tilth/neighbour/pair_list.hpp"
#include "tilth/neighbour/pair_owner.hpp"
#include "tilth/neighbour/rebuild_every_step.hpp"

namespace tilth {

class brute_force : public rebuild_every_step<brute_force> {
 public:
  /// All pairs with |x_i - x_j| < R_i + R_j + margin.
  static void find_pairs(const particle_store& p, double margin, pair_list& out) {
    const std::size_t n = p.size();
    out.clear(n);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i || !owns_pair(p.radius[i], p.id[i], p.radius[j], p.id[j])) continue;
        const double reach = p.radius[i] + p.radius[j] + margin;
        if ((p.position[i] - p.position[j]).squaredNorm() < reach * reach)
          out.partner.push_back(static_cast<std::uint32_t>(j));
      }
      out.close_row();
    }
  }
};

}  // namespace tilth
