#pragma once
// Two-level fractional factorial designs 2^(k-p), k = 3..11, with the minimum-aberration
// generators of Montgomery, Design and Analysis of Experiments (Table 8.14, after Box, Hunter
// & Hunter): the first k - p factors form a full factorial in standard order and each
// generated factor is the product of the base columns its generator names (E = ABCD ...).
// The defining relation, its words and the design resolution (the shortest word) come with the
// design; the tests check each resolution against the published one.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/doe/factor_names.hpp"
#include "tilth/doe/response_surface_designs.hpp"

namespace tilth::doe {

struct fractional_factorial_design {
  design_matrix design;
  std::vector<std::string> generators;        ///< "E=ABCD", in the factor letters A, B, ... (no I)
  std::vector<std::uint32_t> defining_words;  ///< every word of I = ..., bit f for factor f
  int resolution = 0;                         ///< length of the shortest word; 0 for a full factorial
};

namespace detail {

/// Generators of 2^(k-p): one string of base-factor letters per generated factor.
inline std::vector<std::string> fraction_generators(int k, int p) {
  struct entry {
    int k, p;
    std::vector<std::string> words;
  };
  static const std::vector<entry> table = {
      {3, 1, {"AB"}},
      {4, 1, {"ABC"}},
      {5, 1, {"ABCD"}},
      {5, 2, {"AB", "AC"}},
      {6, 1, {"ABCDE"}},
      {6, 2, {"ABC", "BCD"}},
      {6, 3, {"AB", "AC", "BC"}},
      {7, 1, {"ABCDEF"}},
      {7, 2, {"ABCD", "ABDE"}},
      {7, 3, {"ABC", "BCD", "ACD"}},
      {7, 4, {"AB", "AC", "BC", "ABC"}},
      {8, 2, {"ABCD", "ABEF"}},
      {8, 3, {"ABC", "ABD", "BCDE"}},
      {8, 4, {"BCD", "ACD", "ABC", "ABD"}},
      {9, 2, {"ACDFG", "BCEFG"}},
      {9, 3, {"ABC", "ACDE", "ABDF"}},
      {9, 4, {"BCDE", "ACDE", "ABDE", "ABCE"}},
      {9, 5, {"ABC", "BCD", "ACD", "ABD", "ABCD"}},
      {10, 3, {"ABCG", "BCDE", "ACDF"}},
      {10, 4, {"BCDF", "ACDF", "ABDE", "ABCE"}},
      {10, 5, {"ABCD", "ABCE", "ABDE", "ACDE", "BCDE"}},
      {10, 6, {"ABC", "BCD", "ACD", "ABD", "ABCD", "AB"}},
      {11, 5, {"CDE", "ABCD", "ABF", "BDEF", "ADEF"}},
      {11, 6, {"ABC", "BCD", "CDE", "ACD", "ADE", "BDE"}},
      {11, 7, {"ABC", "BCD", "ACD", "ABD", "ABCD", "AB", "AC"}},
  };
  for (const auto& e : table)
    if (e.k == k && e.p == p) return e.words;
  return {};
}

inline int letter_index(char c) {
  const std::string letters = "ABCDEFGHJKLMNOPQRSTUVWXYZ";
  const auto at = letters.find(c);
  return at == std::string::npos ? -1 : static_cast<int>(at);
}

}  // namespace detail

/// The 2^(k-p) fraction (p = 0: the full factorial).
inline fractional_factorial_design fractional_factorial(int factors, int fraction) {
  fractional_factorial_design out;
  if (fraction == 0) {
    out.design = full_factorial(factors);
    return out;
  }
  const auto words = detail::fraction_generators(factors, fraction);
  if (words.empty())
    throw parameter_error("fraction", fraction,
                          "one of the tabulated fractions for " + std::to_string(factors) +
                              " factors (k = 3..11; p up to 7, at least 8 runs for k > 4)");
  const int base = factors - fraction;
  const design_matrix cube = full_factorial(base);
  out.design.resize(cube.rows(), factors);
  out.design.leftCols(base) = cube;
  std::vector<std::uint32_t> generator_words;
  for (int g = 0; g < fraction; ++g) {
    Eigen::VectorXd column = Eigen::VectorXd::Ones(cube.rows());
    std::uint32_t word = 1u << (base + g);
    for (char c : words[static_cast<std::size_t>(g)]) {
      const int f = detail::letter_index(c);
      column = column.cwiseProduct(cube.col(f));
      word |= 1u << f;
    }
    out.design.col(base + g) = column;
    out.generators.push_back(factor_letter(base + g) + "=" + words[static_cast<std::size_t>(g)]);
    generator_words.push_back(word);
  }
  // The defining relation: every product of a non-empty subset of the generator words.
  for (std::uint32_t subset = 1; subset < (1u << fraction); ++subset) {
    std::uint32_t word = 0;
    for (int g = 0; g < fraction; ++g)
      if (subset & (1u << g)) word ^= generator_words[static_cast<std::size_t>(g)];
    out.defining_words.push_back(word);
  }
  std::sort(out.defining_words.begin(), out.defining_words.end(), [](std::uint32_t a, std::uint32_t b) {
    return std::popcount(a) != std::popcount(b) ? std::popcount(a) < std::popcount(b) : a < b;
  });
  out.resolution = std::popcount(out.defining_words.front());
  return out;
}

/// A word as letters, e.g. 0b10111 -> "ABCE".
inline std::string word_name(std::uint32_t word) {
  std::string s;
  for (int f = 0; f < 32; ++f)
    if (word & (1u << f)) s += factor_letter(f);
  return s;
}

}  // namespace tilth::doe
