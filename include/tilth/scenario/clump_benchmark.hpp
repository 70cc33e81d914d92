#pragma once
// The engine benchmark "clumps" (docs/performance.md): the settle benchmark's material and walls
// with rigid clumps, half of them two-sphere (members 1 mm apart), half three-sphere (an
// equilateral triangle of side 1 mm), members of R = 1 mm, rho 2500, E 5e6, nu 0.3, e 0.5,
// mu 0.5, mu_r 0.1, g = 9.81 along -z, dt 1e-6 s, skin 0.2 mm. n^3 clumps start at rest on a
// lattice (spacing a in x and y, 2a in z, a = 3.4 mm: the block L x L x 2L with L = n a), each
// turned at random, and fall into the open-topped box L x L. bench/liggghts/clumps.lig is the
// same physics in LIGGGHTS (fix multisphere), its clumps inserted at random in the same block
// (fix insert/pack): the two runs are alike in what they hold, not sphere by sphere.
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "tilth/clump/clump_template.hpp"
#include "tilth/clump/mass_properties.hpp"
#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/random_stream.hpp"
#include "tilth/geometry/box_walls.hpp"
#include "tilth/scenario/lattice_benchmark.hpp"
#include "tilth/simulation.hpp"

namespace tilth {

struct clump_benchmark_setup {
  int n = 14;               ///< clumps per lattice edge (n^3 clumps, 2.5 n^3 spheres)
  double time_step = 1e-6;  ///< s
  std::uint64_t seed = 15485863;
  int threads = 1;
  unsigned spatial_sort_interval = 10;  ///< neighbour builds between spatial sorts (0 = never)
};

using clump_benchmark_simulation = lattice_benchmark_simulation;

/// The benchmark's two templates (members of radius 1 mm): two spheres 1 mm apart, and three
/// on an equilateral triangle of side 1 mm.
inline std::array<clump_template, 2> clump_benchmark_templates() {
  const double r = 1e-3, side = 1e-3, c = side / std::sqrt(3.0);
  clump_template two{"two-sphere", {{vec3(-0.5 * side, 0, 0), r}, {vec3(0.5 * side, 0, 0), r}}};
  clump_template three{"three-sphere",
                       {{vec3(c, 0, 0), r}, {vec3(-0.5 * c, 0.5 * side, 0), r}, {vec3(-0.5 * c, -0.5 * side, 0), r}}};
  return {two, three};
}

inline clump_benchmark_simulation make_clump_benchmark(const clump_benchmark_setup& s) {
  if (!(s.n >= 1 && s.n <= 200)) throw parameter_error("n", s.n, "[1, 200]");
  const double spacing = 3.4e-3, edge = s.n * spacing, height = 2.0 * edge + 2.0 * spacing;

  const material_table materials = detail::benchmark_materials();
  const material_id grain = 0;
  const simulation_settings settings =
      detail::benchmark_settings(s.time_step, s.threads, s.spatial_sort_interval, vec3::Constant(-spacing),
                                 vec3(edge + spacing, edge + spacing, height + 4.0 * spacing));
  const hertz_mindlin law = detail::liggghts_deck_law();  // the LIGGGHTS deck's conventions
  clump_benchmark_simulation sim(materials, settings, law, verlet_list<linked_cell>(0.2e-3));

  box_faces faces;
  faces.z_high = false;
  for (const plane& w : box_walls(vec3::Zero(), vec3(edge, edge, height), grain, faces)) sim.add_wall(w);

  const auto templates = clump_benchmark_templates();
  const std::array<clump_mass_properties, 2> props{mass_properties(templates[0], 2500.0),
                                                   mass_properties(templates[1], 2500.0)};
  random_stream random(s.seed);
  std::size_t k = 0;
  for (int z = 0; z < s.n; ++z)
    for (int y = 0; y < s.n; ++y)
      for (int x = 0; x < s.n; ++x, ++k) {
        const vec3 position(spacing * (x + 0.5), spacing * (y + 0.5), 2.0 * spacing * (z + 0.5));
        // A uniformly random orientation (Shoemake 1992, "Uniform random rotations").
        const double u1 = random.uniform(), u2 = 2.0 * std::numbers::pi * random.uniform(),
                     u3 = 2.0 * std::numbers::pi * random.uniform();
        const Eigen::Quaterniond q(std::sqrt(u1) * std::cos(u3), std::sqrt(1.0 - u1) * std::sin(u2),
                                   std::sqrt(1.0 - u1) * std::cos(u2), std::sqrt(u1) * std::sin(u3));
        sim.add_clump(templates[k % 2], props[k % 2], grain, position, q);
      }
  return sim;
}

}  // namespace tilth
