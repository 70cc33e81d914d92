// tilth-bench-bonded: the bonded straw compression as a benchmark (docs/performance.md).
#include "programs.hpp"

int main(int argc, char** argv) { return tilth::bench::bonded_main(argc, argv); }
