#pragma once
// Shared driver of the engine benchmarks: runs one lattice benchmark and prints the figures,
// ending with the one line that bench/compare_liggghts.sh reads.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "tilth/scenario/lattice_benchmark.hpp"
#include "tilth/study/command_line.hpp"

namespace tilth::bench {

/// Peak resident set size (VmHWM) in bytes, from /proc/self/status; 0 if unavailable.
inline double peak_rss_bytes() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kib = 0;
      status >> kib;
      return kib * 1024.0;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0.0;
}

/// FNV-1a over the bits of every position and velocity: equal digests mean bit-identical
/// states (same build, same thread count -> same digest; a code change that keeps the
/// arithmetic keeps it too).
template <class Simulation>
std::uint64_t state_digest(const Simulation& sim) {
  std::uint64_t h = 14695981039346656037ull;
  const auto mix = [&h](double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    for (int b = 0; b < 8; ++b) h = (h ^ ((bits >> (8 * b)) & 0xffu)) * 1099511628211ull;
  };
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      mix(p.position[i][c]);
      mix(p.velocity[i][c]);
    }
  return h;
}

inline int run_benchmark(int argc, char** argv, lattice_benchmark_setup::kind kind, int default_n,
                         std::uint64_t default_steps, const char* name) {
  CLI::App app{std::string("tilth-bench-") + name + ": the '" + name + "' engine benchmark (docs/performance.md)"};
  lattice_benchmark_setup setup;
  setup.benchmark = kind;
  setup.n = default_n;
  std::uint64_t steps = default_steps;
  app.add_option("--n", setup.n, "spheres per lattice edge, N = n^3");
  app.add_option("--steps", steps, "time steps (at least 2)")
      ->check(CLI::Range(std::uint64_t{2}, std::uint64_t{1} << 40));
  app.add_option("--threads", setup.threads, "threads (OpenMP)");
  app.add_option("--sort-interval", setup.spatial_sort_interval,
                 "neighbour-list builds between spatial sorts of the spheres (0 = never; default 10)");
  std::string physics = "liggghts";
  app.add_option(
         "--conventions", physics,
         "liggghts (default: the decks' cdt rolling and |F_n| friction cap, the same physics) or tilth (EDEM type A)")
      ->check(CLI::IsMember({"liggghts", "tilth"}));
  if (const int status = tilth::study::parse_command_line(app, argc, argv); status >= 0) return status;
  setup.physics = physics == "liggghts" ? lattice_benchmark_setup::conventions::liggghts
                                        : lattice_benchmark_setup::conventions::edem;
  try {
    auto sim = make_lattice_benchmark(setup);
    const double n = static_cast<double>(sim.particles().size());
    sim.step();  // set-up (first neighbour build and forces) outside the timed loop
    const auto start = std::chrono::steady_clock::now();
    sim.run(steps - 1);
    const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = n * static_cast<double>(steps - 1) / loop_s;
    std::printf("benchmark=%s N=%.0f steps=%llu threads=%d conventions=%s state_digest=%016llx\n", name, n,
                static_cast<unsigned long long>(steps), setup.threads, physics.c_str(),
                static_cast<unsigned long long>(state_digest(sim)));
    std::printf("particle_steps_per_s=%.6e loop_s=%.4f coordination=%.4f rss_bytes_per_particle=%.1f\n", rate, loop_s,
                sim.coordination_number(), peak_rss_bytes() / n);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tilth-bench-%s: %s\n", name, e.what());
    return 2;
  }
  return 0;
}

}  // namespace tilth::bench
