#pragma once
// Unit-checked bond and cohesion parameters: stiffness per unit area in Pa/m (N/m^3),
// strengths in Pa, bond radius in m, surface energy in J/m^2. A strength given as a
// stiffness, or a radius given in Pa, fails to compile; values become SI doubles once, here.
#include <boost/units/quantity.hpp>
#include <boost/units/systems/si/area.hpp>
#include <boost/units/systems/si/energy.hpp>
#include <boost/units/systems/si/length.hpp>
#include <boost/units/systems/si/pressure.hpp>
#include <string>

#include "tilth/bond/bond_table.hpp"
#include "tilth/material/material_table.hpp"

namespace tilth::units {

using pressure = boost::units::quantity<boost::units::si::pressure>;
using length = boost::units::quantity<boost::units::si::length>;
/// Pa/m = N/m^3: bond stiffness per unit area.
using stiffness_per_area = boost::units::quantity<
    boost::units::divide_typeof_helper<boost::units::si::pressure, boost::units::si::length>::type>;
/// J/m^2: surface energy.
using surface_energy =
    boost::units::quantity<boost::units::divide_typeof_helper<boost::units::si::energy, boost::units::si::area>::type>;

/// A bond family with R_B from the contact radii (the study's rule).
inline bond_parameters bond_family(std::string name, stiffness_per_area normal_stiffness,
                                   stiffness_per_area shear_stiffness, pressure critical_normal_stress,
                                   pressure critical_shear_stress) {
  bond_parameters p;
  p.family = std::move(name);
  p.normal_stiffness_per_area = normal_stiffness.value();
  p.shear_stiffness_per_area = shear_stiffness.value();
  p.critical_normal_stress = critical_normal_stress.value();
  p.critical_shear_stress = critical_shear_stress.value();
  p.validate();
  return p;
}

/// The same with an absolute bond radius.
inline bond_parameters bond_family(std::string name, stiffness_per_area normal_stiffness,
                                   stiffness_per_area shear_stiffness, pressure critical_normal_stress,
                                   pressure critical_shear_stress, length bond_radius) {
  bond_parameters p =
      bond_family(std::move(name), normal_stiffness, shear_stiffness, critical_normal_stress, critical_shear_stress);
  p.radius_rule = bond_radius_rule::absolute;
  p.radius_value = bond_radius.value();
  p.validate();
  return p;
}

/// Interaction values with a JKR surface energy.
inline interaction cohesive_interaction(double restitution, double static_friction, double rolling_friction,
                                        surface_energy gamma) {
  interaction i;
  i.restitution = restitution;
  i.static_friction = static_friction;
  i.rolling_friction = rolling_friction;
  i.surface_energy = gamma.value();
  return i;
}

}  // namespace tilth::units
