// tilth-contact-curve: the force-overlap curve of a normal contact law (Hertz or JKR) in a
// The program's code is contact_curve.cpp, compiled once in the programs' library (examples/CMakeLists.txt).
#include "program_entries.hpp"

int main(int argc, char** argv) { return tilth_examples::contact_curve::run(argc, argv); }
