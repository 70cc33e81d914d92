// tilth-bench-dense: the contact-kernel-bound "dense" benchmark (docs/performance.md).
#include "programs.hpp"

int main(int argc, char** argv) { return tilth::bench::dense_main(argc, argv); }
