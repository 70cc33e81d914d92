// tilth-doe: designs, ANOVA, steepest ascent and optimisation of response surfaces, in the
// The program's code is doe.cpp, compiled once in the programs' library (examples/CMakeLists.txt).
#include "program_entries.hpp"

int main(int argc, char** argv) { return tilth_examples::doe::run(argc, argv); }
