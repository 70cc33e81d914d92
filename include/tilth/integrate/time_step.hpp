#pragma once
// Time step estimates (docs/physics.md §6).
#include <cmath>

namespace tilth {

/// Rayleigh time step T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (EDEM, LIGGGHTS).
inline double rayleigh_time_step(double radius, double density, double shear_modulus, double poisson_ratio) {
  return 3.14159265358979323846 * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766);
}

/// Constant of the elastic Hertz contact time t = c (m*^2 / (R* E*^2 v))^{1/5}:
/// c = 2 (2/5) B(2/5, 1/2) (15/16)^{2/5} = 2.86830 (EDEM and LIGGGHTS round it to 2.87).
inline double hertz_contact_time_constant() {
  const double beta = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  return 2.0 * 0.4 * beta * std::pow(15.0 / 16.0, 0.4);
}

/// Elastic Hertz contact duration at impact speed v (no damping; damping lengthens it).
inline double hertz_contact_time(double effective_mass, double effective_radius, double effective_youngs_modulus,
                                 double impact_speed) {
  return hertz_contact_time_constant() *
         std::pow(effective_mass * effective_mass /
                      (effective_radius * effective_youngs_modulus * effective_youngs_modulus * impact_speed),
                  0.2);
}

}  // namespace tilth
