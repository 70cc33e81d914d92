#pragma once
// Unit-checked material builders: the only door through which Boost.Units quantities enter.
// They convert once to SI doubles, so a density given in Pa fails to compile.
#include <boost/units/quantity.hpp>
#include <boost/units/systems/si/mass_density.hpp>
#include <boost/units/systems/si/pressure.hpp>
#include <string>

#include "tilth/material/material.hpp"

namespace tilth::units {

using mass_density = boost::units::quantity<boost::units::si::mass_density>;
using pressure = boost::units::quantity<boost::units::si::pressure>;

inline material material_from_shear_modulus(std::string name, mass_density density, pressure shear_modulus,
                                            double poisson_ratio) {
  return material::from_shear_modulus(std::move(name), density.value(), shear_modulus.value(), poisson_ratio);
}

inline material material_from_youngs_modulus(std::string name, mass_density density, pressure youngs_modulus,
                                             double poisson_ratio) {
  return material::from_youngs_modulus(std::move(name), density.value(), youngs_modulus.value(), poisson_ratio);
}

}  // namespace tilth::units
