// tilth-bench-clumps: the settle benchmark with rigid clumps (docs/performance.md).
#include "programs.hpp"

int main(int argc, char** argv) { return tilth::bench::clumps_main(argc, argv); }
