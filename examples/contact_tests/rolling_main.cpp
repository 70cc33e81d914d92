// tilth-rolling-test: the straw rolled from 7 cm down a 30 deg soil incline onto level soil; a
// sweep of the straw-soil rolling friction against the distance 8.38 cm (Xu et al. 2024, §5).
// See examples/contact_tests/README.md.
#include "contact_programs.hpp"

int main(int argc, char** argv) {
  return tilth::study::contact_test_main(
      tilth::study::contact_test::rolling,
      "tilth-rolling-test: the straw rolled from 7 cm down a 30 deg soil incline onto level soil; a sweep of the "
      "straw-soil rolling friction against the distance 8.38 cm",
      argc, argv);
}
