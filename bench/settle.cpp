// tilth-bench-settle: the neighbour-search-bound "settle" benchmark.
#include "bench_main.hpp"

int main(int argc, char** argv) {
  return tilth::bench::run_benchmark(argc, argv, tilth::lattice_benchmark_setup::kind::settle, 20, 30000, "settle");
}
