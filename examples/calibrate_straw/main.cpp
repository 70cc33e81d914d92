// tilth-calibrate-straw: the study's calibration of the straw bond parameters against the
// The program's code is calibrate_straw.cpp, compiled once in the programs' library (examples/CMakeLists.txt).
#include "program_entries.hpp"

int main(int argc, char** argv) { return tilth_examples::calibrate_straw::run(argc, argv); }
