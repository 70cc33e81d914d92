#pragma once
// The null BondModel: no bonds. The bond issue adds parallel_bond beside it.
//
// BondModel concept, as the simulation sees it so far:
//   template <class Sim> void add_forces(Sim&)   adds bond forces and torques to the particles
namespace tilth {

struct no_bonds {
  template <class Simulation>
  void add_forces(Simulation&) {}
};

}  // namespace tilth
