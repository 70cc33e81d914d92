#pragma once
// Two-level full factorials and the response-surface designs in coded levels:
// - full_factorial(k): 2^k runs in standard (Yates) order, factor A alternating fastest;
// - box_behnken(k, centre): Box & Behnken (1960, Technometrics 2:455). For k = 3, 4, 5 every
//   pair of factors at (+-1, +-1) with the others at 0 (12, 24, 40 runs); for k = 6 and 7 the
//   published incomplete blocks of three factors at (+-1, +-1, +-1): six blocks, 48 runs, and
//   the seven blocks of a balanced incomplete block design, 56 runs. Then the centre runs.
//   Within a block the first factor alternates fastest, which gives the standard order of
//   Myers & Montgomery, Response Surface Methodology (tested against their Example 7.5);
// - central_composite(k, centre, alpha): the 2^k factorial, 2k axial runs at +-alpha, then the
//   centre runs; rotatable alpha = (2^k)^{1/4}, face-centred alpha = 1, inscribed = the
//   rotatable design scaled so the axial runs sit at +-1.
#include <cmath>
#include <vector>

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

/// The factor blocks of the Box-Behnken design for k factors (0-based factor indices).
inline std::vector<std::vector<int>> box_behnken_blocks(int factors) {
  if (factors == 6) return {{0, 1, 3}, {1, 2, 4}, {2, 3, 5}, {0, 3, 4}, {1, 4, 5}, {0, 2, 5}};
  if (factors == 7) return {{3, 4, 5}, {0, 5, 6}, {1, 4, 6}, {0, 1, 3}, {2, 3, 6}, {1, 2, 5}, {0, 2, 4}};
  std::vector<std::vector<int>> pairs;
  for (int a = 0; a < factors; ++a)
    for (int b = a + 1; b < factors; ++b) pairs.push_back({a, b});
  return pairs;
}

inline design_matrix box_behnken(int factors, int centre_points) {
  if (factors < 3 || factors > 7) throw parameter_error("factors", factors, "[3, 7]");
  if (centre_points < 0) throw parameter_error("centre points", centre_points, "[0, inf)");
  const auto blocks = box_behnken_blocks(factors);
  Eigen::Index edge_runs = 0;
  for (const auto& b : blocks) edge_runs += Eigen::Index{1} << b.size();
  design_matrix d = design_matrix::Zero(edge_runs + centre_points, factors);
  Eigen::Index r = 0;
  for (const auto& block : blocks)
    for (int s = 0; s < (1 << block.size()); ++s, ++r)
      for (std::size_t m = 0; m < block.size(); ++m) d(r, block[m]) = (s >> m) & 1 ? 1.0 : -1.0;
  return d;
}

/// tilth's default centre points: 5 for 3 to 5 factors (the study's 17-run design for 3), 6 for 6 and 7.
inline int default_box_behnken_centre_points(int factors) { return factors <= 5 ? 5 : 6; }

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
