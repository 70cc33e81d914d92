#pragma once
// A half pair list in compressed-row form: row i lists the partners j of the pairs that i
// owns, sorted by j. Each unordered pair appears once (see pair_owner.hpp).
#include <cstdint>
#include <vector>

namespace tilth {

struct pair_list {
  std::vector<std::uint32_t> row_start{0};  ///< size rows()+1
  std::vector<std::uint32_t> partner;

  [[nodiscard]] std::size_t size() const noexcept { return partner.size(); }
  [[nodiscard]] std::size_t rows() const noexcept { return row_start.size() - 1; }

  void clear(std::size_t reserve_rows = 0) {
    row_start.clear();
    row_start.reserve(reserve_rows + 1);
    row_start.push_back(0);
    partner.clear();
  }
  /// Closes the current row (the partners pushed since the last close).
  void close_row() { row_start.push_back(static_cast<std::uint32_t>(partner.size())); }

  template <class Archive>
  void checkpoint(Archive& a) {
    a(row_start, partner);
    if constexpr (Archive::loading) {
      bool sorted = !row_start.empty() && row_start.front() == 0 && row_start.back() == partner.size();
      for (std::size_t r = 1; sorted && r < row_start.size(); ++r) sorted = row_start[r - 1] <= row_start[r];
      if (!sorted) a.fail("a pair list whose rows do not add up");
    }
  }

  /// f(i, j, k) for every pair, k its position in the list (the index of its history).
  template <class F>
  void for_each_pair(F&& f) const {
    for (std::uint32_t i = 0; i < rows(); ++i)
      for (std::uint32_t k = row_start[i]; k < row_start[i + 1]; ++k) f(i, partner[k], k);
  }
};

}  // namespace tilth
