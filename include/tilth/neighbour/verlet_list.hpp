#pragma once
// Verlet list: pairs found by Finder with a skin, reused until some sphere has moved more than
// half the skin since the last build (then no pair can have closed the skin unseen).
#include <algorithm>
#include <utility>
#include <vector>

#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/neighbour/linked_cell.hpp"
#include "tilth/neighbour/pair_list.hpp"

namespace tilth {

template <class Finder = linked_cell>
class verlet_list {
 public:
  verlet_list() = default;  // not explicit: the engine's `NeighbourSearch search = {}` default argument
  explicit verlet_list(double skin) : skin_(check::non_negative("neighbour skin", skin)) {}

  [[nodiscard]] bool needs_rebuild(const particle_store& p, double margin) const {
    if (!built_ || p.size() != reference_.size() || margin != built_margin_) return true;
    const double limit_squared = 0.25 * skin_ * skin_;
    for (std::size_t i = 0; i < p.size(); ++i)
      if ((p.position[i] - reference_[i]).squaredNorm() > limit_squared) return true;
    return false;
  }

  bool update(const particle_store& p, double margin) {
    if (!needs_rebuild(p, margin)) return false;
    rebuild(p, margin);
    return true;
  }

  /// The same, with the largest squared displacement since the last build measured by the
  /// caller against reference_positions() (the engine does it in its parallel drift pass).
  bool update(const particle_store& p, double margin, double max_displacement_squared) {
    const bool stale = !built_ || p.size() != reference_.size() || margin != built_margin_;
    // A NaN displacement rebuilds (and the finder refuses the positions that made it).
    if (!stale && max_displacement_squared <= 0.25 * skin_ * skin_) return false;
    rebuild(p, margin);
    return true;
  }

  /// Positions at the last build, or null before the first.
  [[nodiscard]] const vec3* reference_positions() const noexcept { return built_ ? reference_.data() : nullptr; }

  [[nodiscard]] const pair_list& pairs() const noexcept { return current_; }
  [[nodiscard]] const pair_list& previous_pairs() const noexcept { return previous_; }
  [[nodiscard]] double skin() const noexcept { return skin_; }
  [[nodiscard]] std::uint64_t builds() const noexcept { return builds_; }
  /// Spheres in the reference positions (those of the last build).
  [[nodiscard]] std::size_t reference_count() const noexcept { return reference_.size(); }

  /// The list, its reference positions and its counters through a checkpoint archive
  /// (io/checkpoint.hpp): a loaded list is the one that was saved, so it is rebuilt when the
  /// saved one would have been.
  template <class Archive>
  void checkpoint(Archive& a) {
    a.expect("neighbour skin", skin_);
    a(built_, built_margin_, builds_, reference_, current_, previous_);
  }

 private:
  void rebuild(const particle_store& p, double margin) {
    std::swap(current_, previous_);
    Finder::find_pairs(p, margin + skin_, current_);
    reference_ = p.position;
    built_margin_ = margin;
    built_ = true;
    ++builds_;
  }

  double skin_ = 0.0;
  bool built_ = false;
  double built_margin_ = 0.0;
  std::uint64_t builds_ = 0;
  std::vector<vec3> reference_;
  pair_list current_;
  pair_list previous_;
};

}  // namespace tilth
