// tilth-straw-compression: the study's axial compression test of the bonded corn-straw
// The program's code is straw_compression.cpp, compiled once in the programs' library (examples/CMakeLists.txt).
#include "program_entries.hpp"

int main(int argc, char** argv) { return tilth_examples::straw_compression::run(argc, argv); }
