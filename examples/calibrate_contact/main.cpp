// tilth-calibrate-contact: the study's straw-soil contact calibration (Xu et al. 2024, §5) in its
// order - drop test (restitution), tilting test (static friction), inclined rolling test (rolling
// friction) - each later test using the values found before it; in parallel and resumable.
// The program is in examples/contact_tests/contact_programs.cpp; see README.md here.
#include "../contact_tests/contact_programs.hpp"

int main(int argc, char** argv) { return tilth::study::calibrate_contact_main(argc, argv); }
