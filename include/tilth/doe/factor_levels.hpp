#pragma once
// Coded levels (-1, 0, +1) and actual values. A factor on a linear scale maps
// actual = centre + coded * half_range; on a log scale the same holds for ln(actual), so the
// centre is the geometric mean of low and high (for parameters spanning decades, such as
// bond stiffness per area).
#include <cmath>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"

namespace tilth::doe {

enum class level_scale { linear, log };

struct factor_levels {
  std::string name;
  double low = -1.0, high = 1.0;
  level_scale scale = level_scale::linear;

  void validate() const {
    if (!std::isfinite(low) || !std::isfinite(high) || !(low < high))
      throw parameter_error("levels of factor " + name,
                            "low " + tilth::detail::format_number(low) + ", high " + tilth::detail::format_number(high),
                            "finite values with low < high");
    if (scale == level_scale::log && !(low > 0.0))
      throw parameter_error("low level of log-scale factor " + name, low, "(0, high)");
  }
  [[nodiscard]] double transform(double actual) const { return scale == level_scale::log ? std::log(actual) : actual; }
  [[nodiscard]] double centre() const {
    return 0.5 * (transform(low) + transform(high));
  }  ///< on the transformed scale
  [[nodiscard]] double half_range() const { return 0.5 * (transform(high) - transform(low)); }

  [[nodiscard]] double to_actual(double coded) const {
    const double t = centre() + coded * half_range();
    return scale == level_scale::log ? std::exp(t) : t;
  }
  [[nodiscard]] double to_coded(double actual) const {
    if (scale == level_scale::log && !(actual > 0.0))
      throw parameter_error("value of log-scale factor " + name, actual, "(0, inf)");
    return (transform(actual) - centre()) / half_range();
  }
};

inline level_scale parse_level_scale(const std::string& text) {
  if (text.empty() || text == "linear") return level_scale::linear;
  if (text == "log") return level_scale::log;
  throw parameter_error("scale", text, "linear or log");
}

}  // namespace tilth::doe
