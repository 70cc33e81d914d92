#pragma once
// Two-level full factorials and the response-surface designs in coded levels:
// - full_factorial(k): 2^k runs in standard (Yates) order, factor A alternating fastest;
// - box_behnken(k, centre): every pair of factors at (+-1, +-1) with the others at 0, then
//   the centre runs (Box & Behnken 1960, the pair construction for k = 3, 4, 5: 12, 24 and
//   40 edge runs; k = 6, 7 use incomplete-block tables and are not provided yet);
// - central_composite(k, centre, alpha): the 2^k factorial, 2k axial runs at +-alpha, then the
//   centre runs; rotatable alpha = (2^k)^{1/4}, face-centred alpha = 1, inscribed = the
//   rotatable design scaled so the axial runs sit at +-1.
#include <cmath>

#include "tilth/core/errors.hpp"
#include "tilth/doe/plackett_burman.hpp"

namespace tilth::doe {

inline design_matrix full_factorial(int factors) {
  if (factors < 1 || factors > 20) throw parameter_error("factors", factors, "[1, 20]");
  const Eigen::Index runs = Eigen::Index{1} << factors;
  design_matrix d(runs, factors);
  for (Eigen::Index r = 0; r < runs; ++r)
    for (int c = 0; c < factors; ++c) d(r, c) = ((r >> c) & 1) ? 1.0 : -1.0;
  return d;
}

inline design_matrix box_behnken(int factors, int centre_points) {
  if (factors < 3 || factors > 5) throw parameter_error("factors", factors, "[3, 5] (Box-Behnken for 6 and 7 not yet)");
  if (centre_points < 0) throw parameter_error("centre points", centre_points, "[0, inf)");
  const int pairs = factors * (factors - 1) / 2;
  design_matrix d = design_matrix::Zero(4 * pairs + centre_points, factors);
  Eigen::Index r = 0;
  for (int a = 0; a < factors; ++a)
    for (int b = a + 1; b < factors; ++b)
      for (int s = 0; s < 4; ++s, ++r) {
        d(r, a) = (s & 1) ? 1.0 : -1.0;
        d(r, b) = (s & 2) ? 1.0 : -1.0;
      }
  return d;
}

enum class axial_distance { rotatable, face_centred, inscribed };

inline double rotatable_alpha(int factors) { return std::pow(std::ldexp(1.0, factors), 0.25); }

inline design_matrix central_composite(int factors, int centre_points, axial_distance alpha_kind) {
  if (factors < 2 || factors > 10) throw parameter_error("factors", factors, "[2, 10]");
  if (centre_points < 0) throw parameter_error("centre points", centre_points, "[0, inf)");
  const design_matrix cube = full_factorial(factors);
  const double alpha = alpha_kind == axial_distance::face_centred ? 1.0 : rotatable_alpha(factors);
  design_matrix d = design_matrix::Zero(cube.rows() + 2 * factors + centre_points, factors);
  d.topRows(cube.rows()) = cube;
  for (int f = 0; f < factors; ++f) {
    d(cube.rows() + 2 * f, f) = -alpha;
    d(cube.rows() + 2 * f + 1, f) = alpha;
  }
  if (alpha_kind == axial_distance::inscribed) d /= alpha;
  return d;
}

}  // namespace tilth::doe
