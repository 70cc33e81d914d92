#pragma once
// Linked-cell pair search over the particles' bounding box, built by counting sort (so the
// result does not depend on anything but positions, radii and ids).
//
// Cells are sized by the smallest sphere (2 R_min + margin, so a small sphere scans its 27
// neighbour cells); a sphere scans the cells within its own reach 2 R_i + margin, which
// suffices because it owns only pairs with spheres no larger than itself (pair_owner.hpp).
// The cell size is raised where needed to keep the scan of the largest sphere within
// 8 cells each way and the grid within ~8 cells per particle.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "tilth/core/errors.hpp"
#include "tilth/core/particle_store.hpp"
#include "tilth/neighbour/pair_list.hpp"
#include "tilth/neighbour/pair_owner.hpp"
#include "tilth/neighbour/rebuild_every_step.hpp"

namespace tilth {

class linked_cell : public rebuild_every_step<linked_cell> {
 public:
  /// All pairs with |x_i - x_j| < R_i + R_j + margin. The grid buffers persist per thread.
  static void find_pairs(const particle_store& p, double margin, pair_list& out) {
    thread_local grid g;
    g.build(p, margin);
    g.collect(p, margin, out);
  }

 private:
  struct grid {
    vec3 origin;
    double cell_size = 0.0;
    std::int64_t dims[3] = {1, 1, 1};
    std::vector<std::uint32_t> cell_start;  // size cells+1
    std::vector<std::uint32_t> sorted;      // particle indices by cell
    std::vector<std::uint32_t> cell_of;     // per particle

    void build(const particle_store& p, double margin) {
      const std::size_t n = p.size();
      vec3 lo = vec3::Constant(0.0), hi = vec3::Constant(0.0);
      double r_min = 0.0, r_max = 0.0;
      if (n > 0) {
        lo = hi = p.position[0];
        r_min = r_max = p.radius[0];
        bool finite = p.position[0].allFinite();
        for (std::size_t i = 1; i < n; ++i) {
          finite = finite && p.position[i].allFinite();
          lo = lo.cwiseMin(p.position[i]);
          hi = hi.cwiseMax(p.position[i]);
          r_min = std::min(r_min, p.radius[i]);
          r_max = std::max(r_max, p.radius[i]);
        }
        // A position that is not finite has no cell (the engine's runaway check stops a run first).
        if (!finite) throw parameter_error("sphere positions", "not finite", "finite numbers (the run has blown up)");
      }
      const vec3 extent = (hi - lo).cwiseMax(vec3::Constant(1e-300));
      double h = std::max(2.0 * r_min + margin, (2.0 * r_max + margin) / 8.0);
      const double volume_per_cell_floor = extent.prod() / (8.0 * static_cast<double>(n) + 64.0);
      h = std::max(h, std::cbrt(volume_per_cell_floor));
      if (!(h > 0.0)) h = 1.0;
      // At most 64 (n + 64) cells, whatever the box's shape: a sphere flung far along one axis
      // (a run blowing up) makes the box long and thin, where the volume floor alone allows more
      // cells than memory (or than an integer) holds.
      const double most_cells = 64.0 * (static_cast<double>(n) + 64.0);
      const auto cells_of = [&extent](double size) {
        double c = 1.0;
        for (int d = 0; d < 3; ++d) c *= std::floor(extent[d] / size) + 1.0;
        return c;
      };
      while (cells_of(h) > most_cells) h *= 2.0;
      cell_size = h;
      origin = lo;
      std::int64_t cells = 1;
      for (int d = 0; d < 3; ++d) {
        dims[d] = std::max<std::int64_t>(1, static_cast<std::int64_t>(extent[d] / h) + 1);
        cells *= dims[d];
      }
      cell_of.resize(n);
      cell_start.assign(static_cast<std::size_t>(cells) + 1, 0);
      for (std::size_t i = 0; i < n; ++i) {
        cell_of[i] = static_cast<std::uint32_t>(linear(coordinate(p.position[i])));
        ++cell_start[cell_of[i] + 1];
      }
      for (std::size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
      sorted.resize(n);
      std::vector<std::uint32_t>& fill = scratch_fill();
      fill.assign(cell_start.begin(), cell_start.end() - 1);
      for (std::size_t i = 0; i < n; ++i) sorted[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    }

    void collect(const particle_store& p, double margin, pair_list& out) const {
      const std::size_t n = p.size();
      out.clear(n);
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t row_begin = out.partner.size();
        const auto c = coordinate(p.position[i]);
        const auto reach = static_cast<std::int64_t>(std::ceil((2.0 * p.radius[i] + margin) / cell_size));
        const vec3& xi = p.position[i];
        for (std::int64_t z = std::max<std::int64_t>(0, c[2] - reach); z <= std::min(dims[2] - 1, c[2] + reach); ++z)
          for (std::int64_t y = std::max<std::int64_t>(0, c[1] - reach); y <= std::min(dims[1] - 1, c[1] + reach); ++y)
            for (std::int64_t x = std::max<std::int64_t>(0, c[0] - reach); x <= std::min(dims[0] - 1, c[0] + reach);
                 ++x) {
              const std::int64_t cell = (z * dims[1] + y) * dims[0] + x;
              for (std::uint32_t s = cell_start[cell]; s < cell_start[cell + 1]; ++s) {
                const std::uint32_t j = sorted[s];
                if (j == i || !owns_pair(p.radius[i], p.id[i], p.radius[j], p.id[j])) continue;
                const double touch = p.radius[i] + p.radius[j] + margin;
                if ((xi - p.position[j]).squaredNorm() < touch * touch) out.partner.push_back(j);
              }
            }
        std::sort(out.partner.begin() + static_cast<std::ptrdiff_t>(row_begin), out.partner.end());
        out.close_row();
      }
    }

    [[nodiscard]] std::array<std::int64_t, 3> coordinate(const vec3& x) const {
      std::array<std::int64_t, 3> c{};
      for (int d = 0; d < 3; ++d)
        c[d] = std::clamp<std::int64_t>(static_cast<std::int64_t>((x[d] - origin[d]) / cell_size), 0, dims[d] - 1);
      return c;
    }
    [[nodiscard]] std::int64_t linear(const std::array<std::int64_t, 3>& c) const {
      return (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    }
    static std::vector<std::uint32_t>& scratch_fill() {
      thread_local std::vector<std::uint32_t> fill;
      return fill;
    }
  };
};

}  // namespace tilth
