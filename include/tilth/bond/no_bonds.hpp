#pragma once
// The null BondModel: no bonds (parallel_bonds.hpp has the bonded model).
//
// BondModel concept, as the simulation sees it:
//   template <class Sim> void add_forces(Sim&)   adds bond forces and torques to the particles,
//                                                after the contact forces, every evaluation
// optional:
//   void renumber(const std::vector<std::uint32_t>& new_index)   follows spatial reordering
//   double shortest_period(); settings().min_steps_per_period      enters the stable time step
//   template <class Archive> void checkpoint(Archive&)             its state, to save a simulation
namespace tilth {

struct no_bonds {
  template <class Archive>
  void checkpoint(Archive&) {}
  template <class Simulation>
  void add_forces(Simulation&) {}
};

}  // namespace tilth
