#pragma once
// Plackett-Burman screening designs (Plackett & Burman 1946, Biometrika 33:305) in coded
// levels, for every multiple of 4 from 8 to 48 runs.
// - 8, 12, 16, 20, 24, 32, 44, 48 runs: cyclic. The first row is the generator, each next row
//   its cyclic shift one place to the right, and a last row of all -1. For N - 1 a prime
//   q = 3 mod 4 the generator is the quadratic-residue (Paley) row: '+' at 0 and at the
//   squares mod q. For 8, 12, 20 and 24 that is exactly the published generator (tested), and
//   the 20-run design is the layout of the straw study's Table 3. For 16 runs (15 not prime)
//   the published generator is used.
// - 28 and 36 runs: Paley's second construction from q = 13 and 17 (q = 1 mod 4), and 40 runs:
//   the 20-run design doubled, [H H; H -H]. These are Hadamard designs equivalent to (not
//   row-for-row equal to) the published 28-, 36- and 40-run layouts; they are orthogonal and
//   balanced (tested).
// Columns beyond the factors are dummies that carry the residual.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"

namespace tilth::doe {

/// Coded design: one row per run, one column per factor, entries -1, 0, +1.
using design_matrix = Eigen::MatrixXd;

namespace detail {

/// Legendre symbol of a mod the odd prime q: 0, +1 (a square) or -1.
inline int quadratic_character(int a, int q) {
  a = ((a % q) + q) % q;
  if (a == 0) return 0;
  for (int x = 1; x < q; ++x)
    if ((x * x) % q == a) return 1;
  return -1;
}

/// The cyclic design from a generator row of length N - 1.
inline design_matrix cyclic_design(const std::vector<int>& generator) {
  const int columns = static_cast<int>(generator.size());
  const int runs = columns + 1;
  design_matrix d(runs, columns);
  for (int r = 0; r < runs - 1; ++r)
    for (int c = 0; c < columns; ++c)
      d(r, c) = generator[static_cast<std::size_t>(((c - r) % columns + columns) % columns)];
  d.row(runs - 1).setConstant(-1.0);
  return d;
}

/// Hadamard matrix of order 2(q + 1) by Paley's second construction, q = 1 mod 4 prime.
inline Eigen::MatrixXd paley_two(int q) {
  const int m = q + 1;
  Eigen::MatrixXd conference = Eigen::MatrixXd::Zero(m, m);
  for (int i = 1; i < m; ++i) conference(0, i) = conference(i, 0) = 1.0;
  for (int i = 0; i < q; ++i)
    for (int j = 0; j < q; ++j) conference(i + 1, j + 1) = quadratic_character(j - i, q);
  Eigen::MatrixXd h(2 * m, 2 * m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double c = conference(i, j);
      if (i == j)
        h.block<2, 2>(2 * i, 2 * j) << 1.0, 1.0, 1.0, -1.0;  // I (x) [1 1; 1 -1]
      else
        h.block<2, 2>(2 * i, 2 * j) << c, -c, -c, -c;  // C (x) [1 -1; -1 -1]
    }
  return h;
}

/// Design from a Hadamard matrix: rows signed so the first column is all +1, which is dropped.
inline design_matrix from_hadamard(Eigen::MatrixXd h) {
  for (Eigen::Index r = 0; r < h.rows(); ++r)
    if (h(r, 0) < 0.0) h.row(r) *= -1.0;
  return h.rightCols(h.cols() - 1);
}

}  // namespace detail

/// The N-run design with N - 1 columns (factors first, then dummies); N a multiple of 4 in [8, 48].
inline design_matrix plackett_burman(int runs) {
  if (runs < 8 || runs > 48 || runs % 4 != 0) throw parameter_error("runs", runs, "a multiple of 4 in [8, 48]");
  if (runs == 16) {
    std::vector<int> g;
    for (char c : std::string("++++-+-++--+---")) g.push_back(c == '+' ? 1 : -1);
    return detail::cyclic_design(g);
  }
  if (runs == 28) return detail::from_hadamard(detail::paley_two(13));
  if (runs == 36) return detail::from_hadamard(detail::paley_two(17));
  if (runs == 40) {
    Eigen::MatrixXd h20(20, 20);
    h20 << Eigen::VectorXd::Ones(20), plackett_burman(20);
    Eigen::MatrixXd h(40, 40);
    h << h20, h20, h20, -h20;
    return detail::from_hadamard(h);
  }
  const int q = runs - 1;  // 7, 11, 19, 23, 31, 43, 47: primes = 3 mod 4
  std::vector<int> g(static_cast<std::size_t>(q));
  for (int i = 0; i < q; ++i) g[static_cast<std::size_t>(i)] = i == 0 ? 1 : detail::quadratic_character(i, q);
  return detail::cyclic_design(g);
}

/// The smallest standard design for `factors` factors (runs a multiple of 4 above factors),
/// or the N-run design when runs is given.
inline design_matrix plackett_burman_for(int factors, int runs = 0) {
  if (factors < 1 || factors > 47) throw parameter_error("factors", factors, "[1, 47]");
  if (runs == 0) runs = 4 * (factors / 4 + 1) < 8 ? 8 : 4 * (factors / 4 + 1);
  if (runs - 1 < factors)
    throw parameter_error("runs", runs, "more than the number of factors (" + std::to_string(factors) + ")");
  return plackett_burman(runs);
}

/// Names of the design's columns: the factors, then dummy_1, dummy_2 ...
inline std::vector<std::string> plackett_burman_column_names(const std::vector<std::string>& factor_names, int runs) {
  std::vector<std::string> names = factor_names;
  for (int k = 1; static_cast<int>(names.size()) < runs - 1; ++k) names.push_back("dummy_" + std::to_string(k));
  return names;
}

}  // namespace tilth::doe
