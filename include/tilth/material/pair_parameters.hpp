#pragma once
// The resolved parameters of one material pair, as the contact laws read them in the hot loop.
#include <cmath>
#include <numbers>

namespace tilth {

struct pair_parameters {
  double effective_youngs_modulus = 0.0;  ///< E*: 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
  double effective_shear_modulus = 0.0;   ///< G*: 1/G* = 2(2-nu_i)(1+nu_i)/E_i + ... (physics.md §1.1)
  double restitution = 1.0;
  /// -2 sqrt(5/6) beta with beta = ln e / sqrt(ln^2 e + pi^2): >= 0 (physics.md §1.2).
  double damping_factor = 0.0;
  double static_friction = 0.0;
  double rolling_friction = 0.0;
};

/// -2 sqrt(5/6) ln e / sqrt(ln^2 e + pi^2), EDEM's restitution damping factor (physics.md §1.2).
inline double restitution_damping_factor(double restitution) {
  const double log_e = std::log(restitution);
  const double beta = log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
  return -2.0 * std::sqrt(5.0 / 6.0) * beta;
}

}  // namespace tilth
