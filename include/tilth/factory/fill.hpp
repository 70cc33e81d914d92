#pragma once
// Particle factories: random sequential placement of non-overlapping spheres (or clumps) in a
// box, a cylinder or an annulus, to a count or a solid fraction, reproducible by seed; staged
// fills (bimodal: large first, then small in the gaps); regular rings of equal spheres in a
// cylindrical shell; and fill-then-settle under gravity. Every sphere lies wholly inside the
// region; no two overlap by more than `overlap_tolerance` (default: none). Random placement
// slows down above a solid fraction of about 0.25 (0.24 reached in a 20 x 20 x 30 mm box of
// 0.5-1 mm spheres with 2000 attempts; the asymptotic jam is 0.38); a fill that cannot reach
// its target within the attempt budget stops with an error that says how far it got
// (settle, then top up).
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "tilth/clump/clump_template.hpp"
#include "tilth/core/errors.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/random_stream.hpp"
#include "tilth/factory/size_distribution.hpp"

namespace tilth {

/// Where to fill: an axis-aligned box, or a cylinder / annulus about the z axis through `centre`.
struct fill_region {
  enum class kind { box, cylinder, annulus };
  kind shape = kind::box;
  vec3 lower = vec3::Zero(), upper = vec3::Zero();  ///< box; for cylinders only z is used
  vec3 centre = vec3::Zero();                       ///< cylinder / annulus axis (x, y)
  double inner_radius = 0.0, outer_radius = 0.0;    ///< annulus (inner 0 = cylinder)

  static fill_region box(const vec3& lower, const vec3& upper) { return {kind::box, lower, upper, {}, 0, 0}; }
  static fill_region cylinder(const vec3& centre, double radius, double z_low, double z_high) {
    return {kind::cylinder, vec3(0, 0, z_low), vec3(0, 0, z_high), centre, 0.0, radius};
  }
  static fill_region annulus(const vec3& centre, double inner, double outer, double z_low, double z_high) {
    return {kind::annulus, vec3(0, 0, z_low), vec3(0, 0, z_high), centre, inner, outer};
  }

  void validate() const {
    if (shape == kind::box) {
      for (int d = 0; d < 3; ++d)
        if (!(upper[d] > lower[d]))
          throw parameter_error("fill box extent", upper[d] - lower[d], "(0, inf) on every axis");
    } else {
      if (!(upper.z() > lower.z())) throw parameter_error("fill cylinder height", upper.z() - lower.z(), "(0, inf)");
      check::positive("fill outer radius", outer_radius);
      if (!(inner_radius >= 0.0 && inner_radius < outer_radius))
        throw parameter_error("fill inner radius", inner_radius, "[0, outer radius)");
    }
  }
  [[nodiscard]] double volume() const {
    if (shape == kind::box) return (upper - lower).prod();
    return std::numbers::pi * (outer_radius * outer_radius - inner_radius * inner_radius) * (upper.z() - lower.z());
  }
  /// A uniformly random centre for a sphere of radius r wholly inside; false if none fits.
  bool sample(random_stream& random, double r, vec3& x) const {
    if (shape == kind::box) {
      for (int d = 0; d < 3; ++d) {
        if (upper[d] - lower[d] < 2.0 * r) return false;
        x[d] = random.uniform(lower[d] + r, upper[d] - r);
      }
      return true;
    }
    const double rin = inner_radius > 0.0 ? inner_radius + r : 0.0, rout = outer_radius - r;
    if (rout <= rin || upper.z() - lower.z() < 2.0 * r) return false;
    const double rho = std::sqrt(random.uniform(rin * rin, rout * rout));  // uniform in area
    const double phi = random.uniform(0.0, 2.0 * std::numbers::pi);
    x = vec3(centre.x() + rho * std::cos(phi), centre.y() + rho * std::sin(phi),
             random.uniform(lower.z() + r, upper.z() - r));
    return true;
  }
};

struct placed_sphere {
  vec3 position;
  double radius;
};

struct fill_target {
  std::size_t count = 0;                    ///< stop at this many spheres (0: no count target)
  double solid_fraction = 0.0;              ///< or at this solid fraction of the region (0: none)
  std::size_t attempts_per_sphere = 10000;  ///< failed placements in a row before giving up
};

/// Random sequential placement, checking against `existing` spheres too (for staged fills).
class sphere_filler {
 public:
  sphere_filler(const fill_region& region, double cell, std::uint64_t seed)
      : region_(region), cell_(cell), random_(seed) {
    region.validate();
    check::positive("fill cell size", cell);
  }

  [[nodiscard]] const std::vector<placed_sphere>& spheres() const noexcept { return spheres_; }
  [[nodiscard]] double solid_volume() const noexcept { return solid_volume_; }
  [[nodiscard]] double solid_fraction() const { return solid_volume_ / region_.volume(); }

  /// Adds spheres from `sizes` until the target is met; returns how many were added.
  std::size_t fill(const size_distribution& sizes, const fill_target& target, double overlap_tolerance = 0.0) {
    if (target.count == 0 && !(target.solid_fraction > 0.0))
      throw parameter_error("fill target", 0.0, "a count > 0 or a solid fraction in (0, 0.74)");
    if (target.solid_fraction < 0.0 || target.solid_fraction >= 0.74)
      throw parameter_error("fill solid fraction", target.solid_fraction, "[0, 0.74)");
    if (sizes.largest() > cell_)
      throw parameter_error("largest radius", sizes.largest(), "(0, cell size " + detail::format_number(cell_) + "]");
    const std::size_t start = spheres_.size();
    std::size_t failures = 0;
    auto done = [&] {
      if (target.count > 0) return spheres_.size() - start >= target.count;
      return solid_fraction() >= target.solid_fraction;
    };
    double r = sizes.sample(random_);
    while (!done()) {
      vec3 x;
      if (region_.sample(random_, r, x) && free_at(x, r, overlap_tolerance)) {
        add(x, r);
        failures = 0;
        r = sizes.sample(random_);
        continue;
      }
      if (++failures >= target.attempts_per_sphere)
        throw parameter_error("fill target",
                              target.count > 0 ? static_cast<double>(target.count) : target.solid_fraction,
                              "reachable by random placement: stopped at " + std::to_string(spheres_.size() - start) +
                                  " spheres, solid fraction " + detail::format_number(solid_fraction()) +
                                  " (random placement slows above ~0.25; settle and fill again)");
    }
    return spheres_.size() - start;
  }

  /// True if a sphere (x, r) overlaps none placed (by more than the tolerance).
  [[nodiscard]] bool free_at(const vec3& x, double r, double tolerance = 0.0) const {
    const auto c = cell_of(x);
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz) {
          const auto it = grid_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == grid_.end()) continue;
          for (std::uint32_t k : it->second) {
            const placed_sphere& s = spheres_[k];
            const double reach = s.radius + r - tolerance;
            if ((s.position - x).squaredNorm() < reach * reach) return false;
          }
        }
    return true;
  }

  void add(const vec3& x, double r) {
    grid_[key(cell_of(x))].push_back(static_cast<std::uint32_t>(spheres_.size()));
    spheres_.push_back({x, r});
    solid_volume_ += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }

  random_stream& random() noexcept { return random_; }

 private:
  [[nodiscard]] std::array<std::int64_t, 3> cell_of(const vec3& x) const {
    return {static_cast<std::int64_t>(std::floor(x.x() / cell_)), static_cast<std::int64_t>(std::floor(x.y() / cell_)),
            static_cast<std::int64_t>(std::floor(x.z() / cell_))};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    // Exact for |cell index| < 2^20 on each axis.
    return (static_cast<std::uint64_t>(c[0] + (1 << 20)) << 42) | (static_cast<std::uint64_t>(c[1] + (1 << 20)) << 21) |
           static_cast<std::uint64_t>(c[2] + (1 << 20));
  }

  fill_region region_;
  double cell_;
  random_stream random_;
  std::vector<placed_sphere> spheres_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
  double solid_volume_ = 0.0;
};

/// One-stage fill.
inline std::vector<placed_sphere> random_fill(const fill_region& region, const size_distribution& sizes,
                                              const fill_target& target, std::uint64_t seed) {
  sphere_filler f(region, sizes.largest(), seed);
  f.fill(sizes, target);
  return f.spheres();
}

/// Bimodal fill: the large spheres first to their target, then the small ones in the gaps.
inline std::vector<placed_sphere> bimodal_fill(const fill_region& region, double large_radius, const fill_target& large,
                                               double small_radius, const fill_target& small, std::uint64_t seed) {
  sphere_filler f(region, std::max(large_radius, small_radius), seed);
  f.fill(size_distribution::constant(large_radius), large);
  f.fill(size_distribution::constant(small_radius), small);
  return f.spheres();
}

/// Spheres per ring of `ring_fill`: as many as fit at `spacing` diameters around the circle, so
/// that neighbours in a ring are at least `spacing` diameters apart (rounding up would overlap
/// them: 39 instead of 38 on the 9.25 mm ring of 0.75 mm spheres overlaps each by 11 um).
inline int ring_count(double ring_radius, double r, double spacing = 1.0) {
  const double step = 2.0 * std::asin(std::min(1.0, r * spacing / ring_radius));  // angle of a chord of 2 r spacing
  return std::max(3, static_cast<int>(std::floor(2.0 * std::numbers::pi / step + 1e-9)));
}

/// Rings of equal spheres (radius r) on the mid-surface of a cylindrical shell about z through
/// `centre`, from z_low to z_high; neighbours in a ring and between rings sit `spacing` x 2r apart
/// (< 1 overlaps them); staggered rings are turned by half a step, aligned ones form columns.
inline std::vector<placed_sphere> ring_fill(const vec3& centre, double ring_radius, double r, double z_low,
                                            double z_high, double spacing = 1.0, bool staggered = true) {
  check::positive("ring radius", ring_radius);
  check::positive("sphere radius", r);
  if (!(spacing > 0.0 && spacing <= 2.0)) throw parameter_error("ring spacing", spacing, "(0, 2] sphere diameters");
  if (!(z_high > z_low)) throw parameter_error("ring z range", z_high - z_low, "(0, inf)");
  const double pitch = 2.0 * r * spacing;
  const int per_ring = ring_count(ring_radius, r, spacing);
  const double step = 2.0 * std::numbers::pi / per_ring;
  // Staggered rings: axial pitch so that a sphere and its two neighbours in the next ring are
  // `pitch` apart; aligned rings: `pitch` between a sphere and the one above it.
  const double half_chord = 2.0 * ring_radius * std::sin(0.25 * step);
  const double axial =
      staggered ? std::sqrt(std::max(pitch * pitch - half_chord * half_chord, 0.25 * pitch * pitch)) : pitch;
  std::vector<placed_sphere> out;
  int ring = 0;
  for (double z = z_low + r; z <= z_high - r + 1e-12 * (z_high - z_low); z += axial, ++ring)
    for (int k = 0; k < per_ring; ++k) {
      const double phi = (k + (staggered ? 0.5 * (ring % 2) : 0.0)) * step;
      out.push_back({centre + vec3(ring_radius * std::cos(phi), ring_radius * std::sin(phi), z), r});
    }
  return out;
}

/// A uniformly random rotation (Shoemake 1992) from the stream.
inline Eigen::Quaterniond random_orientation(random_stream& random) {
  const double u1 = random.uniform(), u2 = 2.0 * std::numbers::pi * random.uniform(),
               u3 = 2.0 * std::numbers::pi * random.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3));
}

struct placed_clump {
  vec3 position;                   ///< of the template origin
  Eigen::Quaterniond orientation;  ///< template frame -> space
  std::size_t shape;               ///< index into the templates
};

/// Clumps of the given templates (chosen with equal probability), randomly oriented, with no
/// member overlapping a member of another clump and every member inside the region.
inline std::vector<placed_clump> random_clump_fill(const fill_region& region, const std::vector<clump_template>& shapes,
                                                   std::size_t count, std::uint64_t seed,
                                                   std::size_t attempts_per_clump = 5000) {
  if (shapes.empty()) throw parameter_error("clump templates", 0.0, "at least one");
  double largest = 0.0, extent = 0.0;
  for (const auto& t : shapes) {
    t.validate();
    for (const auto& m : t.members) {
      largest = std::max(largest, m.radius);
      extent = std::max(extent, m.offset.norm() + m.radius);
    }
  }
  sphere_filler members(region, largest, seed);
  std::vector<placed_clump> out;
  std::size_t failures = 0;
  while (out.size() < count) {
    random_stream& random = members.random();
    const std::size_t shape =
        std::min(shapes.size() - 1, static_cast<std::size_t>(random.uniform() * static_cast<double>(shapes.size())));
    const Eigen::Quaterniond q = random_orientation(random);
    vec3 x;
    bool ok = region.sample(random, extent, x);
    if (ok)
      for (const auto& m : shapes[shape].members)
        if (!members.free_at(x + q * m.offset, m.radius)) {
          ok = false;
          break;
        }
    if (ok) {
      for (const auto& m : shapes[shape].members) members.add(x + q * m.offset, m.radius);
      out.push_back({x, q, shape});
      failures = 0;
    } else if (++failures >= attempts_per_clump) {
      throw parameter_error("clump count", static_cast<double>(count),
                            "reachable by random placement: stopped at " + std::to_string(out.size()));
    }
  }
  return out;
}

/// Runs the simulation until its kinetic energy falls below `energy_threshold` (J), checking
/// every `every` steps; returns the steps taken, or throws if `max_steps` pass first.
template <class Simulation>
std::uint64_t settle(Simulation& sim, double energy_threshold, std::uint64_t max_steps, std::uint64_t every = 100) {
  check::positive("settle energy threshold", energy_threshold);
  const std::uint64_t taken = sim.run(
      max_steps, [](const auto&) {}, every, [&](const auto& s) { return s.kinetic_energy() < energy_threshold; });
  if (sim.kinetic_energy() >= energy_threshold)
    throw parameter_error("settle max_steps", static_cast<double>(max_steps),
                          "enough steps for the kinetic energy to fall below " +
                              detail::format_number(energy_threshold) + " J (it is " +
                              detail::format_number(sim.kinetic_energy()) + " J after them)");
  return taken;
}

}  // namespace tilth
