#pragma once
// Plackett-Burman screening designs (Plackett & Burman 1946, Biometrika 33:305) in coded
// levels: the first row is the published generator, each next row its cyclic shift one place
// to the right, and a last row of all -1. Columns beyond the factors are dummies that carry
// the residual. With the 20-run generator this is exactly the layout of the straw study's
// Table 3 (tested).
#include <Eigen/Core>
#include <string>

#include "tilth/core/errors.hpp"

namespace tilth::doe {

/// Coded design: one row per run, one column per factor, entries -1, 0, +1.
using design_matrix = Eigen::MatrixXd;

/// Generator of the N-run design (N - 1 columns).
inline const char* plackett_burman_generator(int runs) {
  switch (runs) {
    case 8: return "+++-+--";
    case 12: return "++-+++---+-";
    case 16: return "++++-+-++--+---";
    case 20: return "++--++++-+-+----++-";
    case 24: return "+++++-+-++--++--+-+----";
    default: return nullptr;
  }
}

/// The N-run design with N - 1 columns (factors first, then dummies).
inline design_matrix plackett_burman(int runs) {
  const char* generator = plackett_burman_generator(runs);
  if (!generator) throw parameter_error("runs", runs, "one of 8, 12, 16, 20, 24");
  const int columns = runs - 1;
  design_matrix d(runs, columns);
  for (int r = 0; r < runs - 1; ++r)
    for (int c = 0; c < columns; ++c) {
      const int source = ((c - r) % columns + columns) % columns;  // shift right by r
      d(r, c) = generator[source] == '+' ? 1.0 : -1.0;
    }
  d.row(runs - 1).setConstant(-1.0);
  return d;
}

/// The smallest standard design for `factors` factors (runs a multiple of 4 above factors).
inline design_matrix plackett_burman_for(int factors, int runs = 0) {
  if (factors < 1) throw parameter_error("factors", factors, "[1, 23]");
  if (runs == 0)
    for (int n : {8, 12, 16, 20, 24})
      if (n - 1 >= factors) { runs = n; break; }
  if (runs == 0 || runs - 1 < factors)
    throw parameter_error("factors", factors, "at most runs - 1 (23 with 24 runs)");
  return plackett_burman(runs);
}

}  // namespace tilth::doe
