#pragma once
// The two error types of tilth: bad input, and a simulation that diverged.
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

namespace tilth {

namespace detail {
inline std::string format_number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}
/// "(x, y, z)" for any type with x(), y(), z(); a stream, not string +, keeps GCC 12's
/// -Wrestrict false positive (GCC bug 105651) away.
template <class Vector>
std::string format_vector(const Vector& v) {
  std::ostringstream out;
  out.precision(6);
  out << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return out.str();
}
}  // namespace detail

/// Bad input: names the parameter, the value given and the valid range.
class parameter_error : public std::invalid_argument {
 public:
  parameter_error(std::string parameter, const std::string& value, const std::string& valid_range)
      : std::invalid_argument("invalid parameter '" + parameter + "' = " + value + ": valid range is " + valid_range),
        parameter_(std::move(parameter)) {}
  parameter_error(std::string parameter, double value, const std::string& valid_range)
      : parameter_error(std::move(parameter), detail::format_number(value), valid_range) {}

  [[nodiscard]] const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

/// A simulation that diverged: what, at which step, and a time step that would be stable.
class stability_error : public std::runtime_error {
 public:
  stability_error(const std::string& what_diverged, std::uint64_t step, double stable_time_step)
      : std::runtime_error("simulation diverged at step " + std::to_string(step) + ": " + what_diverged +
                           "; a stable time step is at most " + detail::format_number(stable_time_step) + " s"),
        step_(step),
        stable_time_step_(stable_time_step) {}

  [[nodiscard]] std::uint64_t step() const noexcept { return step_; }
  [[nodiscard]] double stable_time_step() const noexcept { return stable_time_step_; }

 private:
  std::uint64_t step_;
  double stable_time_step_;
};

}  // namespace tilth
