#pragma once
// Default factor names as Design-Expert and the factorial-design literature write them:
// A, B, ..., H, J, ... Z (no I, which reads as 1 and as the identity of a defining relation),
// then AA, AB, ...
#include <string>
#include <vector>

namespace tilth::doe {

inline std::string factor_letter(int index) {
  static const std::string letters = "ABCDEFGHJKLMNOPQRSTUVWXYZ";  // 25, no I
  const int n = static_cast<int>(letters.size());
  if (index < n) return std::string(1, letters[static_cast<std::size_t>(index)]);
  const int k = index - n;
  return std::string(1, letters[static_cast<std::size_t>((k / n) % n)]) + letters[static_cast<std::size_t>(k % n)];
}

inline std::vector<std::string> default_factor_names(int factors) {
  std::vector<std::string> names;
  for (int f = 0; f < factors; ++f) names.push_back(factor_letter(f));
  return names;
}

}  // namespace tilth::doe
