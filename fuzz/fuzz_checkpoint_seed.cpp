// Writes the checkpoint harness's seeds: the scene's checkpoint at steps 0, 50 and 400, each as
// a whole file (first byte 1) and as a payload (first byte 0), into the folder given.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_checkpoint_scene.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz-checkpoint-seed <folder>\n");
    return 2;
  }
  const std::filesystem::path folder = argv[1];
  std::filesystem::create_directories(folder);
  auto sim = tilth_fuzz::checkpoint_scene();
  for (const unsigned steps : {0u, 50u, 350u}) {
    sim.run(steps);
    tilth::io::checkpoint_writer w;
    sim.write_checkpoint(w);
    const std::string name = "step_" + std::to_string(sim.step_count());
    std::ofstream(folder / (name + "_file"), std::ios::binary) << '\1' << w.file_bytes();
    std::ofstream(folder / (name + "_payload"), std::ios::binary) << '\0' << w.payload();
  }
  return 0;
}
