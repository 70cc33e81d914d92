#pragma once
// The engine benchmarks "settle" and "dense" (docs/performance.md), with the physics of the
// LIGGGHTS decks that bench/compare_liggghts.sh runs beside them: N = n^3 spheres of R = 1 mm on a simple
// cubic lattice (first centre at a/2), rho 2500, E 5e6, nu 0.3, e 0.5, mu 0.5, mu_r 0.1,
// walls of the same material, g = 9.81 along -z, dt 1e-6 s, skin 0.2 mm, initial velocity
// components uniform in +-0.05 m/s. tilth-settle and the bench programs run it.
#include <cstdint>

#include "tilth/contact/hertz_mindlin.hpp"
#include "tilth/core/parameter_checks.hpp"
#include "tilth/core/random_stream.hpp"
#include "tilth/geometry/box_walls.hpp"
#include "tilth/material/material_table.hpp"
#include "tilth/neighbour/verlet_list.hpp"
#include "tilth/simulation.hpp"

namespace tilth {

struct lattice_benchmark_setup {
  enum class kind { settle, dense };
  kind benchmark = kind::settle;
  int n = 20;                        ///< spheres per lattice edge
  double time_step = 1e-6;           ///< s
  double velocity_amplitude = 0.05;  ///< m/s
  std::uint64_t seed = 15485863;
  int threads = 1;
  /// tilth's defaults (EDEM type A rolling, Coulomb cap on the elastic normal force), or the
  /// conventions of the LIGGGHTS decks (rolling_friction cdt, cap on |F_n|) for parity runs.
  enum class conventions { edem, liggghts };
  conventions physics = conventions::edem;
  unsigned spatial_sort_interval = 10;  ///< neighbour builds between spatial sorts (0 = never)
};

using lattice_benchmark_simulation = simulation<hertz_mindlin, no_bonds, velocity_verlet, verlet_list<linked_cell>>;

namespace detail {
/// The benchmarks' one material (walls of the same): rho 2500, E 5e6, nu 0.3, e 0.5, mu 0.5, mu_r 0.1.
inline material_table benchmark_materials() {
  material_table materials;
  materials.add(material::from_youngs_modulus("grain", 2500.0, 5e6, 0.3));
  materials.set_default_interaction(0.5, 0.5, 0.1);
  return materials;
}
/// The benchmarks' settings: the step, threads, sorting, g = 9.81 along -z and the domain.
inline simulation_settings benchmark_settings(double time_step, int threads, unsigned sort_interval, const vec3& lower,
                                              const vec3& upper) {
  simulation_settings settings;
  settings.time_step = time_step;
  settings.threads = threads;
  settings.spatial_sort_interval = sort_interval;
  settings.gravity = vec3(0.0, 0.0, -9.81);
  settings.domain_lower = lower;
  settings.domain_upper = upper;
  return settings;
}
/// Hertz-Mindlin with the LIGGGHTS decks' conventions: rolling_friction cdt, friction capped by |F_n|.
inline hertz_mindlin liggghts_deck_law() {
  hertz_mindlin law;
  law.rolling().form = constant_torque::convention::liggghts_cdt;
  law.tangential().friction_load = mindlin::coulomb_load::total_normal_magnitude;
  return law;
}
}  // namespace detail

inline lattice_benchmark_simulation make_lattice_benchmark(const lattice_benchmark_setup& s) {
  if (!(s.n >= 1 && s.n <= 400)) throw parameter_error("n", s.n, "[1, 400]");
  check::non_negative("velocity amplitude", s.velocity_amplitude);
  const bool dense = s.benchmark == lattice_benchmark_setup::kind::dense;
  const double radius = 1e-3;
  const double spacing = dense ? 1.99e-3 : 2.2e-3;
  const double edge = s.n * spacing;
  const double height = dense ? edge : (s.n + 3) * spacing;

  const material_table materials = detail::benchmark_materials();
  const material_id grain = 0;
  const simulation_settings settings =
      detail::benchmark_settings(s.time_step, s.threads, s.spatial_sort_interval, vec3::Constant(-spacing),
                                 vec3(edge + spacing, edge + spacing, height + 10.0 * spacing));
  const hertz_mindlin law =
      s.physics == lattice_benchmark_setup::conventions::liggghts ? detail::liggghts_deck_law() : hertz_mindlin{};
  lattice_benchmark_simulation sim(materials, settings, law, verlet_list<linked_cell>(0.2e-3));

  box_faces faces;
  faces.z_high = dense;
  for (const plane& w : box_walls(vec3::Zero(), vec3(edge, edge, height), grain, faces)) sim.add_wall(w);

  random_stream random(s.seed);
  const double a = s.velocity_amplitude;
  for (int z = 0; z < s.n; ++z)
    for (int y = 0; y < s.n; ++y)
      for (int x = 0; x < s.n; ++x) {
        const vec3 position = spacing * vec3(x + 0.5, y + 0.5, z + 0.5);
        const double vx = random.uniform(-a, a), vy = random.uniform(-a, a), vz = random.uniform(-a, a);
        sim.add_sphere({position, radius, grain, vec3(vx, vy, vz), vec3::Zero()});
      }
  return sim;
}

}  // namespace tilth
