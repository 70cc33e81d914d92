// tilth-direct-shear: the composite straw-soil direct shear (Xu et al. 2024, §6).
// The program's code is direct_shear.cpp, compiled once in the programs' library (examples/CMakeLists.txt).
#include "program_entries.hpp"

int main(int argc, char** argv) { return tilth_examples::direct_shear::run(argc, argv); }
