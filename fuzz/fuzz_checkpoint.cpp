// libFuzzer harness: simulation::load_checkpoint on arbitrary bytes, into a small scene with
// every part a checkpoint carries (JKR spheres and a clump, parallel bonds, a plane wall with a
// servo, a moving mesh). The first byte picks the form: odd, the bytes are a whole file (the
// header and checksum are fuzzed); even, the rest is a payload given a valid header and checksum
// here, so that the fuzzer reaches the field reader (a checksum would refuse nearly every
// mutation). A refused file is an io::checkpoint_error and leaves the scene as it was; an
// accepted one must run two steps or stop with a documented error.
//
// Seeds: fuzz-checkpoint-seed <folder> writes the scene's checkpoints at three moments.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fuzz_checkpoint_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if ((data[0] & 1) == 0) {
    tilth::io::checkpoint_writer wrap;
    wrap.raw(bytes.data(), bytes.size());
    bytes = wrap.file_bytes();
  }
  static auto scene = tilth_fuzz::checkpoint_scene();
  auto sim = scene;
  const std::uint64_t steps_before = sim.step_count();
  bool loaded = false;
  try {
    tilth::io::checkpoint_reader reader(std::move(bytes), "fuzz.ckp");
    sim.load_checkpoint(reader);
    loaded = true;
    reader.finish();
  } catch (const tilth::io::checkpoint_error&) {
    // Refused by the simulation: nothing changed (bytes left over are the reader's to refuse).
    if (!loaded && (sim.step_count() != steps_before || sim.particles().size() != scene.particles().size()))
      std::abort();
    return 0;
  }
  tilth_fuzz::expect_documented_errors([&] { sim.run(2); });
  return 0;
}
