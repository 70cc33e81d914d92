// tilth-settle: N = n^3 spheres released from a lattice into a box and settled under gravity.
// The program's code is settle.cpp, compiled once in the programs' library (examples/CMakeLists.txt).
#include "program_entries.hpp"

int main(int argc, char** argv) { return tilth_examples::settle::run(argc, argv); }
