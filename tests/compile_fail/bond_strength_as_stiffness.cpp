// Must NOT compile: a bond strength (Pa) given where a stiffness per area (Pa/m) belongs.
#include <boost/units/systems/si.hpp>

#include "tilth/units/bond_builder.hpp"

int main() {
  using namespace boost::units;
  const auto f = tilth::units::bond_family("skin_skin", 1e6 * si::pascal, 1e9 * si::pascal / si::meter,
                                           1e6 * si::pascal, 1e6 * si::pascal);
  return f.normal_stiffness_per_area > 0 ? 0 : 1;
}
