// The bench programs' code, in one translation unit: settle, dense and clumps run the same
// simulation type, which is compiled once here; each program (settle.cpp, dense.cpp, ...) is a
// main that calls its function. See docs/performance.md.
#include "programs.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "bench_main.hpp"
#include "tilth/scenario/clump_benchmark.hpp"
#include "tilth/straw/straw_compression.hpp"
#include "tilth/study/command_line.hpp"

namespace tilth::bench {

int settle_main(int argc, char** argv) {
  return run_benchmark(argc, argv, lattice_benchmark_setup::kind::settle, 20, 30000, "settle");
}

int dense_main(int argc, char** argv) {
  return run_benchmark(argc, argv, lattice_benchmark_setup::kind::dense, 20, 10000, "dense");
}

// tilth-bench-bonded: the bonded straw compression of the default straw model (the study's
// segment, docs/straw-model.md) as a benchmark: the steps of tilth-straw-compression from the
// start of loading, timed.
int bonded_main(int argc, char** argv) {
  CLI::App app{"tilth-bench-bonded: the bonded straw compression as a benchmark (docs/performance.md)"};
  tilth::straw_compression_setup setup;
  std::uint64_t steps = 20000;
  app.add_option("--steps", steps, "time steps (at least 2; the full test to 3 mm takes about 75,000)")
      ->check(CLI::Range(std::uint64_t{2}, std::uint64_t{1} << 40));
  app.add_option("--threads", setup.threads, "threads (OpenMP)")->check(CLI::Range(1, 1024));
  app.add_option("--seed", setup.geometry.seed, "the pulp packing's seed");
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;
  try {
    tilth::straw_compression_rig rig = tilth::make_straw_compression(setup);
    auto& sim = rig.sim;
    const double n = static_cast<double>(sim.particles().size());
    const double bonds = static_cast<double>(sim.bonds().intact_count());
    sim.step();  // set-up (first neighbour build and forces) outside the timed loop
    const auto start = std::chrono::steady_clock::now();
    sim.run(steps - 1);
    const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "benchmark=bonded N=%.0f bonds=%.0f intact=%zu steps=%llu threads=%d plate_force_N=%.6g state_digest=%016llx\n",
        n, bonds, sim.bonds().intact_count(), static_cast<unsigned long long>(steps), setup.threads,
        sim.wall_force(rig.top_plate).z(), static_cast<unsigned long long>(state_digest(sim)));
    std::printf("particle_steps_per_s=%.6e loop_s=%.4f bonds_per_particle=%.4f rss_bytes_per_particle=%.1f\n",
                n * static_cast<double>(steps - 1) / loop_s, loop_s, 2.0 * bonds / n, peak_rss_bytes() / n);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tilth-bench-bonded: %s\n", e.what());
    return 2;
  }
  return 0;
}

// tilth-bench-clumps: the settle benchmark with rigid two- and three-sphere clumps
// (scenario/clump_benchmark.hpp).
int clumps_main(int argc, char** argv) {
  CLI::App app{"tilth-bench-clumps: the 'clumps' engine benchmark (docs/performance.md)"};
  tilth::clump_benchmark_setup setup;
  std::uint64_t steps = 20000;
  app.add_option("--n", setup.n, "clumps per lattice edge, n^3 clumps (2.5 n^3 spheres)")->check(CLI::Range(1, 200));
  app.add_option("--steps", steps, "time steps (at least 2)")
      ->check(CLI::Range(std::uint64_t{2}, std::uint64_t{1} << 40));
  app.add_option("--threads", setup.threads, "threads (OpenMP)")->check(CLI::Range(1, 1024));
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;
  try {
    auto sim = tilth::make_clump_benchmark(setup);
    const double n = static_cast<double>(sim.particles().size());
    sim.step();  // set-up (first neighbour build and forces) outside the timed loop
    const auto start = std::chrono::steady_clock::now();
    sim.run(steps - 1);
    const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    double height = 0.0;
    for (const auto& b : sim.bodies()) height += b.position.z();
    std::printf("benchmark=clumps N=%.0f clumps=%zu steps=%llu threads=%d mean_height_m=%.6g state_digest=%016llx\n", n,
                sim.bodies().size(), static_cast<unsigned long long>(steps), setup.threads,
                height / static_cast<double>(sim.bodies().size()), static_cast<unsigned long long>(state_digest(sim)));
    std::printf("particle_steps_per_s=%.6e loop_s=%.4f coordination=%.4f rss_bytes_per_particle=%.1f\n",
                n * static_cast<double>(steps - 1) / loop_s, loop_s, sim.coordination_number(), peak_rss_bytes() / n);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tilth-bench-clumps: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace tilth::bench
