#pragma once
// A material: density and elastic constants in SI doubles (Boost.Units builders in units/).
#include <cmath>
#include <limits>
#include <string>

#include "tilth/core/parameter_checks.hpp"

namespace tilth {

struct material {
  std::string name;
  double density = 0.0;         ///< kg/m^3
  double youngs_modulus = 0.0;  ///< Pa; +inf for a rigid wall material
  double poisson_ratio = 0.0;

  [[nodiscard]] bool rigid() const noexcept { return std::isinf(youngs_modulus); }
  [[nodiscard]] double shear_modulus() const noexcept { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }

  static material from_youngs_modulus(std::string name, double density, double youngs_modulus, double poisson_ratio) {
    check::positive(name + ".density", density);
    check::positive(name + ".youngs_modulus", youngs_modulus);
    check::in_open(name + ".poisson_ratio", poisson_ratio, -1.0, 0.5);
    return material{std::move(name), density, youngs_modulus, poisson_ratio};
  }

  /// The study's Table 1 gives shear moduli: E = 2G(1 + nu).
  static material from_shear_modulus(std::string name, double density, double shear_modulus, double poisson_ratio) {
    check::positive(name + ".shear_modulus", shear_modulus);
    check::in_open(name + ".poisson_ratio", poisson_ratio, -1.0, 0.5);
    return from_youngs_modulus(std::move(name), density, 2.0 * shear_modulus * (1.0 + poisson_ratio), poisson_ratio);
  }

  /// A wall material without a modulus: it adds no compliance to E* and G*.
  static material rigid_wall(std::string name) {
    return material{std::move(name), std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                    0.0};
  }
};

}  // namespace tilth
