#pragma once
// The NeighbourSearch interface for a pair finder used without a Verlet skin: the list is
// rebuilt at every call of update().
//
// NeighbourSearch concept, as the simulation sees it:
//   bool update(const particle_store&, double margin)   rebuilds if needed; true if it did
//   bool update(const particle_store&, double margin, double max_displacement_squared)
//                                                       the same, told how far the spheres
//                                                       moved since the last build (the engine
//                                                       measures it in its drift pass)
//   const vec3* reference_positions() const             positions at the last build, or null
//                                                       when the list is rebuilt every step
//   bool needs_rebuild(const particle_store&, double margin) const
//   const pair_list& pairs() const                      pairs within R_i + R_j + margin (at least)
//   const pair_list& previous_pairs() const             the list before the last rebuild
//   double skin() const                                 how far beyond reach the list looks
//   template <class Archive> void checkpoint(Archive&)  optional: its state (io/checkpoint.hpp)
#include <utility>

#include "tilth/core/particle_store.hpp"
#include "tilth/neighbour/pair_list.hpp"

namespace tilth {

template <class Finder>
class rebuild_every_step {
 public:
  bool update(const particle_store& p, double margin) {
    std::swap(current_, previous_);
    Finder::find_pairs(p, margin, current_);
    return true;
  }
  bool update(const particle_store& p, double margin, double /*max_displacement_squared*/) { return update(p, margin); }
  [[nodiscard]] const vec3* reference_positions() const noexcept { return nullptr; }
  [[nodiscard]] bool needs_rebuild(const particle_store&, double) const noexcept { return true; }
  [[nodiscard]] double skin() const noexcept { return 0.0; }
  [[nodiscard]] const pair_list& pairs() const noexcept { return current_; }
  [[nodiscard]] const pair_list& previous_pairs() const noexcept { return previous_; }
  template <class Archive>
  void checkpoint(Archive& a) {
    a(current_, previous_);
  }

 private:
  pair_list current_;
  pair_list previous_;
};

}  // namespace tilth
