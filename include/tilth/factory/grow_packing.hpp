#pragma once
// Dense random packings by growth. Random sequential placement stalls near a solid fraction of
// 0.3 (fill.hpp); granular materials pack at 0.55-0.65. Here the spheres are first placed
// loosely at a fraction of their radii, in the order given (the straw's pulp: the large ones
// first, then the small ones into the gaps), and then grow together to their full radii while
// the overlaps are relaxed away, pair by pair (projection, in the manner of the force-biased
// algorithm of Moscinski, Bargiel, Rycerz & Jacobs 1989, Mol. Simul. 3:201-212, which reaches
// 0.60-0.64 for equal spheres). The region confines every sphere wholly inside it. The result
// is reproducible by seed and no two spheres overlap (the spheres grow past their radii by
// `margin` and shrink back, so neighbours end a little apart), so bonds formed on it start
// stress-free and the contact law sees no pre-load.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/factory/fill.hpp"

namespace tilth {

struct growth_settings {
  double placement_fraction = 0.2;  ///< solid fraction of the loose placement (radii scaled down to reach it)
  int growth_steps = 200;           ///< radius increments from the placement to the full radii
  int max_sweeps = 600;             ///< relaxation sweeps per increment before it counts as jammed
  int max_backoffs = 8;             ///< jams (each backs off and halves the increment) before giving up
  double margin = 0.005;  ///< the spheres grow to (1 + margin) x their radii, then shrink back: every pair ends apart

  void validate() const {
    if (!(placement_fraction > 0.0 && placement_fraction <= 0.3))
      throw parameter_error("growth placement fraction", placement_fraction,
                            "(0, 0.3] (random placement stalls above)");
    if (growth_steps < 1 || growth_steps > 100000) throw parameter_error("growth steps", growth_steps, "[1, 1e5]");
    if (max_sweeps < 1 || max_sweeps > 1000000) throw parameter_error("growth max sweeps", max_sweeps, "[1, 1e6]");
    if (max_backoffs < 0 || max_backoffs > 1000)
      throw parameter_error("growth max backoffs", max_backoffs, "[0, 1000]");
    if (!(margin > 0.0 && margin <= 0.05)) throw parameter_error("growth margin", margin, "(0, 0.05] of the radii");
  }
};

struct growth_result {
  std::vector<placed_sphere> spheres;  ///< in the order of the radii given
  double solid_fraction = 0.0;         ///< sphere volume / region volume
  double largest_overlap = 0.0;        ///< m, between two spheres at the end
  int sweeps = 0;                      ///< relaxation sweeps in all
};

namespace detail {

/// Moves x so that a sphere of radius r lies wholly inside the region.
inline void confine(const fill_region& region, double r, vec3& x) {
  if (region.shape == fill_region::kind::box) {
    for (int d = 0; d < 3; ++d) x[d] = std::clamp(x[d], region.lower[d] + r, region.upper[d] - r);
    return;
  }
  x.z() = std::clamp(x.z(), region.lower.z() + r, region.upper.z() - r);
  const double dx = x.x() - region.centre.x(), dy = x.y() - region.centre.y();
  const double rho = std::hypot(dx, dy);
  const double outer = region.outer_radius - r, inner = region.inner_radius > 0.0 ? region.inner_radius + r : 0.0;
  const double wanted = std::clamp(rho, inner, outer);
  if (wanted == rho) return;
  if (rho > 0.0) {
    x.x() = region.centre.x() + dx * wanted / rho;
    x.y() = region.centre.y() + dy * wanted / rho;
  } else {
    x.x() = region.centre.x() + wanted;
  }
}

/// A dense cell grid over the region's bounding box, rebuilt each sweep (linked lists by cell).
class growth_grid {
 public:
  growth_grid(const fill_region& region, double cell) : cell_(cell) {
    if (region.shape == fill_region::kind::box) {
      lower_ = region.lower;
      upper_ = region.upper;
    } else {
      lower_ = vec3(region.centre.x() - region.outer_radius, region.centre.y() - region.outer_radius, region.lower.z());
      upper_ = vec3(region.centre.x() + region.outer_radius, region.centre.y() + region.outer_radius, region.upper.z());
    }
    for (int d = 0; d < 3; ++d) cells_[d] = std::max(1, static_cast<int>(std::ceil((upper_[d] - lower_[d]) / cell_)));
    head_.assign(static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2], -1);
  }
  void build(const std::vector<placed_sphere>& s) {
    std::fill(head_.begin(), head_.end(), -1);
    next_.assign(s.size(), -1);
    for (std::size_t k = 0; k < s.size(); ++k) {
      const std::size_t c = index(cell_of(s[k].position));
      next_[k] = head_[c];
      head_[c] = static_cast<int>(k);
    }
  }
  /// Calls f(j) for every sphere j in the cells around x.
  template <class F>
  void around(const vec3& x, F&& f) const {
    const auto c = cell_of(x);
    for (int i = std::max(0, c[0] - 1); i <= std::min(cells_[0] - 1, c[0] + 1); ++i)
      for (int j = std::max(0, c[1] - 1); j <= std::min(cells_[1] - 1, c[1] + 1); ++j)
        for (int k = std::max(0, c[2] - 1); k <= std::min(cells_[2] - 1, c[2] + 1); ++k)
          for (int m = head_[index({i, j, k})]; m >= 0; m = next_[static_cast<std::size_t>(m)])
            f(static_cast<std::size_t>(m));
  }

 private:
  [[nodiscard]] std::array<int, 3> cell_of(const vec3& x) const {
    std::array<int, 3> c{};
    for (int d = 0; d < 3; ++d)
      c[d] = std::clamp(static_cast<int>(std::floor((x[d] - lower_[d]) / cell_)), 0, cells_[d] - 1);
    return c;
  }
  [[nodiscard]] std::size_t index(const std::array<int, 3>& c) const {
    return (static_cast<std::size_t>(c[2]) * cells_[1] + c[1]) * cells_[0] + c[0];
  }
  double cell_;
  vec3 lower_, upper_;
  std::array<int, 3> cells_{};
  std::vector<int> head_, next_;
};

}  // namespace detail

/// Spheres of the given radii (placed in this order) grown to a dense packing inside the region.
inline growth_result grow_packing(const fill_region& region, const std::vector<double>& radii, std::uint64_t seed,
                                  const growth_settings& s = {}) {
  region.validate();
  s.validate();
  if (radii.empty()) throw parameter_error("growth sphere count", 0.0, "at least one sphere");
  double volume = 0.0, smallest = radii.front(), largest = radii.front();
  for (double r : radii) {
    check::positive("growth sphere radius", r);
    volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    smallest = std::min(smallest, r);
    largest = std::max(largest, r);
  }
  const double fraction = volume / region.volume();
  if (!(fraction < 0.7))
    throw parameter_error("growth solid fraction", fraction, "(0, 0.7): no random packing of spheres is denser");
  const double start = std::min(1.0, std::cbrt(s.placement_fraction / fraction));

  // Loose placement at the scaled radii, in the given order (runs of equal radii fill together).
  sphere_filler filler(region, start * largest, seed);
  for (std::size_t k = 0; k < radii.size();) {
    std::size_t end = k;
    while (end < radii.size() && radii[end] == radii[k]) ++end;
    filler.fill(size_distribution::constant(start * radii[k]), {end - k, 0.0, 100000});
    k = end;
  }
  growth_result out;
  out.spheres = filler.spheres();
  for (std::size_t k = 0; k < radii.size(); ++k) out.spheres[k].radius = radii[k];

  detail::growth_grid grid(region, 2.0 * largest * 1.05);
  std::vector<double> weight(radii.size());  // share of an overlap a sphere moves: the lighter moves more
  for (std::size_t k = 0; k < radii.size(); ++k) weight[k] = radii[k] * radii[k] * radii[k];
  // Candidate pairs within reach + skin, kept until a sphere has moved a quarter of the skin.
  const double skin = 0.3 * smallest;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  std::vector<vec3> at_build(radii.size());
  auto build_pairs = [&](double scale) {
    grid.build(out.spheres);
    pairs.clear();
    for (std::size_t i = 0; i < out.spheres.size(); ++i) {
      at_build[i] = out.spheres[i].position;
      grid.around(out.spheres[i].position, [&](std::size_t j) {
        if (j <= i) return;
        const double reach = scale * (out.spheres[i].radius + out.spheres[j].radius) + skin;
        if ((out.spheres[i].position - out.spheres[j].position).squaredNorm() < reach * reach)
          pairs.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
      });
    }
  };
  auto moved_too_far = [&] {
    for (std::size_t i = 0; i < out.spheres.size(); ++i)
      if ((out.spheres[i].position - at_build[i]).squaredNorm() > 0.0625 * skin * skin) return true;
    return false;
  };
  auto relax = [&](double scale, double allowed) {
    build_pairs(scale);  // each step: the reach grew
    for (int sweep = 0; sweep < s.max_sweeps; ++sweep) {
      ++out.sweeps;
      if (sweep > 0 && sweep % 8 == 0 && moved_too_far()) build_pairs(scale);
      double worst = 0.0;
      for (const auto& [i, j] : pairs) {
        placed_sphere& a = out.spheres[i];
        placed_sphere& b = out.spheres[j];
        const vec3 d = a.position - b.position;
        const double reach = scale * (a.radius + b.radius), distance_squared = d.squaredNorm();
        if (distance_squared >= reach * reach) continue;
        const double distance = std::sqrt(distance_squared);
        const vec3 n = distance > 0.0 ? vec3(d / distance) : vec3::UnitX();
        const double overlap = reach - distance;
        worst = std::max(worst, overlap);
        const double share_a = weight[j] / (weight[i] + weight[j]);
        a.position += (1.0005 * overlap * share_a) * n;  // a hair past contact, so a pair does not re-close by rounding
        b.position -= (1.0005 * overlap * (1.0 - share_a)) * n;
        detail::confine(region, scale * a.radius, a.position);
        detail::confine(region, scale * b.radius, b.position);
      }
      if (worst <= allowed) {
        if (!moved_too_far()) return worst;
        build_pairs(scale);  // a pair the list missed could still overlap: check again with a fresh list
      }
    }
    return -1.0;
  };
  // Grow past the full radii by the margin, relaxed each step to within a fraction of it; the
  // overlaps left at the last step are smaller than what shrinking back by the margin opens. A
  // step that does not relax (a local jam) backs off below the last relaxed radii and goes on in
  // half the increment.
  const double full = 1.0 + s.margin;
  double scale = start, increment = (full - start) / s.growth_steps;
  for (int backoffs = 0; scale < full;) {
    const double next = std::min(full, scale + increment);
    for (auto& x : out.spheres) detail::confine(region, next * x.radius, x.position);
    const double allowed = (next < full ? 2.0 : 0.9) * s.margin * smallest;
    if (relax(next, allowed) >= 0.0) {
      scale = next;
      continue;
    }
    if (++backoffs > s.max_backoffs)
      throw parameter_error("solid fraction", fraction,
                            "a packing that growth can relax in this region (it jammed " + std::to_string(backoffs) +
                                " times; the last at " + detail::format_number(std::pow(next, 3) * fraction) +
                                "): lower the solid fraction");
    increment *= 0.5;
    scale = std::max(start, scale - increment);
    for (auto& x : out.spheres) detail::confine(region, scale * x.radius, x.position);
    relax(scale, 2.0 * s.margin * smallest);
  }
  // At the full radii: no overlap left (checked, and reported as it is).
  grid.build(out.spheres);
  for (std::size_t i = 0; i < out.spheres.size(); ++i)
    grid.around(out.spheres[i].position, [&](std::size_t j) {
      if (j <= i) return;
      const double gap =
          (out.spheres[i].position - out.spheres[j].position).norm() - out.spheres[i].radius - out.spheres[j].radius;
      out.largest_overlap = std::max(out.largest_overlap, -gap);
    });
  out.solid_fraction = fraction;
  return out;
}

}  // namespace tilth
