// Same input, same seed, same thread count -> the same output, bit for bit.
#include <doctest/doctest.h>

#include "tilth/scenario/lattice_benchmark.hpp"

namespace {

tilth::particle_store settle(int threads, std::uint64_t steps) {
  tilth::lattice_benchmark_setup setup;
  setup.n = 6;
  setup.threads = threads;
  auto sim = tilth::make_lattice_benchmark(setup);
  sim.run(steps);
  return sim.particles();
}

bool identical(const tilth::particle_store& a, const tilth::particle_store& b) {
  return a.position == b.position && a.velocity == b.velocity && a.angular_velocity == b.angular_velocity;
}

double largest_position_difference(const tilth::particle_store& a, const tilth::particle_store& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a.position[i] - b.position[i]).norm());
  return d;
}

}  // namespace

TEST_SUITE("validation") {

TEST_CASE("a run repeated with the same thread count is identical bit for bit") {
  CHECK(identical(settle(1, 3000), settle(1, 3000)));
#ifdef _OPENMP
  CHECK(identical(settle(2, 3000), settle(2, 3000)));
  CHECK(identical(settle(3, 3000), settle(3, 3000)));  // more parts than cores still deterministic
#endif
}

TEST_CASE("threads change only the summation order: positions agree to 1e-9 of a radius after 1000 steps") {
#ifdef _OPENMP
  const double d = largest_position_difference(settle(1, 1000), settle(2, 1000));
  MESSAGE("largest position difference, 1 vs 2 threads: " << d << " m");
  CHECK(d < 1e-12);  // radius 1 mm
#else
  MESSAGE("built without OpenMP: one thread only");
#endif
}

TEST_CASE("threads outside the valid range are refused") {
  tilth::lattice_benchmark_setup setup;
  setup.n = 2;
  setup.threads = 0;
  CHECK_THROWS_AS(tilth::make_lattice_benchmark(setup), tilth::parameter_error);
}

}  // TEST_SUITE
