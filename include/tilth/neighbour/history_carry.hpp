#pragma once
// Moves contact history from an old candidate list to a rebuilt one. Lists are sorted by
// partner (per row for pair lists), so one merge finds the survivors; new entries start
// with a default-constructed (empty) history.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "tilth/neighbour/pair_list.hpp"

namespace tilth {

namespace detail {
template <class History>
void merge_carry(const std::uint32_t* old_keys, std::size_t old_count, const History* old_history,
                 const std::uint32_t* new_keys, std::size_t new_count, History* new_history) {
  std::size_t a = 0;
  for (std::size_t b = 0; b < new_count && a < old_count; ++b) {
    while (a < old_count && old_keys[a] < new_keys[b]) ++a;
    if (a < old_count && old_keys[a] == new_keys[b]) new_history[b] = old_history[a];
  }
}
}  // namespace detail

/// Pair lists: rows keyed by particle index, each sorted by partner.
template <class History>
void carry_history(const pair_list& old_list, const std::vector<History>& old_history, const pair_list& new_list,
                   std::vector<History>& new_history) {
  new_history.assign(new_list.size(), History{});
  if (old_history.size() != old_list.size()) return;
  const std::size_t rows = std::min(old_list.rows(), new_list.rows());
  for (std::size_t i = 0; i < rows; ++i) {
    const std::uint32_t a = old_list.row_start[i], b = new_list.row_start[i];
    detail::merge_carry(old_list.partner.data() + a, old_list.row_start[i + 1] - a, old_history.data() + a,
                        new_list.partner.data() + b, new_list.row_start[i + 1] - b, new_history.data() + b);
  }
}

/// One sorted list of particle indices (the wall candidates).
template <class History>
void carry_history(const std::vector<std::uint32_t>& old_keys, const std::vector<History>& old_history,
                   const std::vector<std::uint32_t>& new_keys, std::vector<History>& new_history) {
  new_history.assign(new_keys.size(), History{});
  if (old_history.size() != old_keys.size()) return;
  detail::merge_carry(old_keys.data(), old_keys.size(), old_history.data(), new_keys.data(), new_keys.size(),
                      new_history.data());
}

}  // namespace tilth
