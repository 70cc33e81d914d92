// tilth-impact: one two-body impact, for checking a material pair and for validation.
// The program's code is impact.cpp, compiled once in the programs' library (examples/CMakeLists.txt).
#include "program_entries.hpp"

int main(int argc, char** argv) { return tilth_examples::impact::run(argc, argv); }
