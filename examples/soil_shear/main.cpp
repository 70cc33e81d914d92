// tilth-soil-shear: the direct shear test of the study's soil (soil/soil_shear.hpp) at each
// The program's code is soil_shear.cpp, compiled once in the programs' library (examples/CMakeLists.txt).
#include "program_entries.hpp"

int main(int argc, char** argv) { return tilth_examples::soil_shear::run(argc, argv); }
