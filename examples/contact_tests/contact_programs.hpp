#pragma once
// The entries of the contact-calibration programs, compiled once in contact_programs.cpp.
#include "tilth/study/contact_test_kind.hpp"

namespace tilth::study {

/// tilth-drop-test, tilth-tilt-test, tilth-rolling-test: the sweep of one test.
int contact_test_main(contact_test t, const char* description, int argc, char** argv);
/// tilth-calibrate-contact: the three in order.
int calibrate_contact_main(int argc, char** argv);

}  // namespace tilth::study
