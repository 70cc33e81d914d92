#pragma once
// Randomised run order, reproducible by seed with every compiler: a Fisher-Yates shuffle
// drawn from tilth::random_stream (std::shuffle's algorithm is implementation-defined).
#include <cstdint>
#include <numeric>
#include <vector>

#include "tilth/core/random_stream.hpp"
#include "tilth/doe/plackett_burman.hpp"

namespace tilth::doe {

/// A permutation of 0..runs-1: entry i is the standard-order index of the i-th run to perform.
inline std::vector<int> random_run_order(int runs, std::uint64_t seed) {
  std::vector<int> order(static_cast<std::size_t>(runs));
  std::iota(order.begin(), order.end(), 0);
  random_stream random(seed);
  for (int i = runs - 1; i > 0; --i) {
    const auto j = static_cast<int>(random.uniform() * (i + 1));  // uniform in [0, i]
    std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j < i ? j : i)]);
  }
  return order;
}

/// The design's rows in the given order.
inline design_matrix reorder_runs(const design_matrix& d, const std::vector<int>& order) {
  design_matrix out(d.rows(), d.cols());
  for (std::size_t i = 0; i < order.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = d.row(order[i]);
  return out;
}

}  // namespace tilth::doe
