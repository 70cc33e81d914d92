// tilth-bench-dense: the contact-kernel-bound "dense" benchmark.
#include "bench_main.hpp"

int main(int argc, char** argv) {
  return tilth::bench::run_benchmark(argc, argv, tilth::lattice_benchmark_setup::kind::dense, 20, 10000, "dense");
}
