#pragma once
// The path of steepest ascent (or descent) from the design centre along the fitted linear
// coefficients of the chosen factors (Montgomery, Design and Analysis of Experiments, §11.2):
// the step of the chosen reference factor is given in coded units (or in its actual units,
// with its levels); every other factor moves in proportion to its coefficient,
// Delta x_j = Delta x_ref * b_j / |b_ref|, signed so the fitted response rises (or falls).
#include <cmath>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/doe/factor_levels.hpp"

namespace tilth::doe {

/// Coded points of the path: row s is the centre plus (s + 1) steps.
inline std::vector<std::vector<double>> steepest_path(const std::vector<double>& coefficients, std::size_t reference,
                                                      double reference_step, int steps, bool descent = false) {
  if (reference >= coefficients.size())
    throw parameter_error("reference factor", static_cast<double>(reference), "one of the chosen factors");
  if (!(std::abs(coefficients[reference]) > 0.0))
    throw parameter_error("coefficient of the reference factor", coefficients[reference], "non-zero");
  if (!(reference_step > 0.0)) throw parameter_error("step", reference_step, "(0, inf) coded units");
  if (steps < 1) throw parameter_error("steps", steps, "[1, inf)");
  const double sign = descent ? -1.0 : 1.0;
  const double scale = sign * reference_step / std::abs(coefficients[reference]);
  std::vector<std::vector<double>> path;
  for (int s = 1; s <= steps; ++s) {
    std::vector<double> point(coefficients.size());
    for (std::size_t j = 0; j < coefficients.size(); ++j) point[j] = s * scale * coefficients[j];
    path.push_back(point);
  }
  return path;
}

/// A step of the reference factor in its actual units, as coded units: the change in value on a
/// linear scale, the ratio (> 1) of successive values on a log scale.
inline double coded_step(const factor_levels& reference, double actual_step) {
  reference.validate();
  if (reference.scale == level_scale::log) {
    if (!(actual_step > 0.0) || actual_step == 1.0)
      throw parameter_error("step of log-scale factor " + reference.name, actual_step, "a ratio in (0, 1) or (1, inf)");
    return std::abs(std::log(actual_step)) / reference.half_range();
  }
  if (!(std::abs(actual_step) > 0.0))
    throw parameter_error("step of factor " + reference.name, actual_step, "non-zero");
  return std::abs(actual_step) / reference.half_range();
}

}  // namespace tilth::doe
