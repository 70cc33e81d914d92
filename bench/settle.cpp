// tilth-bench-settle: the neighbour-search-bound "settle" benchmark (docs/performance.md).
#include "programs.hpp"

int main(int argc, char** argv) { return tilth::bench::settle_main(argc, argv); }
