// tilth-tilt-test: the straw on a soil groove turned slowly until it slips; a sweep of the
// straw-soil static friction against tan(slip angle) 0.21 (Xu et al. 2024, §5).
// See examples/contact_tests/README.md.
#include "contact_programs.hpp"

int main(int argc, char** argv) {
  return tilth::study::contact_test_main(tilth::study::contact_test::tilt,
                                         "tilth-tilt-test: the straw on a soil groove turned slowly until it slips; a "
                                         "sweep of the straw-soil static friction against tan(slip angle) 0.21",
                                         argc, argv);
}
