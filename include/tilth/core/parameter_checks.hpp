#pragma once
// Validation helpers: every check throws parameter_error naming parameter, value and range.
// Written so that NaN fails every check (comparisons with NaN are false).
#include <cmath>
#include <string>

#include "tilth/core/errors.hpp"
#include "tilth/core/vec3.hpp"

namespace tilth::check {

inline double positive(const std::string& name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) throw parameter_error(name, value, "(0, inf)");
  return value;
}

inline double non_negative(const std::string& name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) throw parameter_error(name, value, "[0, inf)");
  return value;
}

inline double finite(const std::string& name, double value) {
  if (!std::isfinite(value)) throw parameter_error(name, value, "a finite number");
  return value;
}

inline const vec3& finite(const std::string& name, const vec3& value) {
  if (!value.allFinite()) {
    throw parameter_error(name, detail::format_vector(value), "finite components");
  }
  return value;
}

/// lo < value <= hi (open below, closed above), e.g. restitution in (0, 1].
inline double in_left_open(const std::string& name, double value, double lo, double hi) {
  if (!(value > lo && value <= hi)) {
    throw parameter_error(name, value, "(" + detail::format_number(lo) + ", " + detail::format_number(hi) + "]");
  }
  return value;
}

/// lo < value < hi, e.g. Poisson ratio in (-1, 0.5).
inline double in_open(const std::string& name, double value, double lo, double hi) {
  if (!(value > lo && value < hi)) {
    throw parameter_error(name, value, "(" + detail::format_number(lo) + ", " + detail::format_number(hi) + ")");
  }
  return value;
}

/// lo <= value <= hi.
inline double in_closed(const std::string& name, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    throw parameter_error(name, value, "[" + detail::format_number(lo) + ", " + detail::format_number(hi) + "]");
  }
  return value;
}

}  // namespace tilth::check
