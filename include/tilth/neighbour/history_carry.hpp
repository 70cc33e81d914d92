#pragma once
// Moves per-pair contact history from the previous pair list to a rebuilt one: rows are
// keyed by particle index and sorted by partner, so one merge per row finds the survivors.
// New pairs start with a default-constructed (empty) history.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "tilth/neighbour/pair_list.hpp"

namespace tilth {

template <class History>
void carry_history(const pair_list& old_list, const std::vector<History>& old_history,
                   const pair_list& new_list, std::vector<History>& new_history) {
  new_history.assign(new_list.size(), History{});
  if (old_history.size() != old_list.size()) return;
  const std::size_t rows = std::min(old_list.rows(), new_list.rows());
  for (std::size_t i = 0; i < rows; ++i) {
    std::uint32_t a = old_list.row_start[i];
    const std::uint32_t a_end = old_list.row_start[i + 1];
    for (std::uint32_t b = new_list.row_start[i]; b < new_list.row_start[i + 1] && a < a_end; ++b) {
      while (a < a_end && old_list.partner[a] < new_list.partner[b]) ++a;
      if (a < a_end && old_list.partner[a] == new_list.partner[b]) new_history[b] = old_history[a];
    }
  }
}

}  // namespace tilth
