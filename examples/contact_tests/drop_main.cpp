// tilth-drop-test: the straw dropped 200 mm onto a bed of bonded soil; a sweep of the straw-soil
// restitution against the measured rebound restitution 0.26 (Xu et al. 2024, §5).
// See examples/contact_tests/README.md.
#include "contact_programs.hpp"

int main(int argc, char** argv) {
  return tilth::study::contact_test_main(tilth::study::contact_test::drop,
                                         "tilth-drop-test: the straw dropped 200 mm onto a bed of bonded soil; a sweep "
                                         "of the straw-soil restitution against the measured rebound restitution 0.26",
                                         argc, argv);
}
