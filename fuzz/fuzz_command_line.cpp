// libFuzzer harness: every program's command line. The first byte picks the program; the rest,
// split at newlines, are its arguments. study::stop_after_parsing() ends each program after a
// successful parse (status 0), so what is fuzzed is the program's own option set as CLI11 and
// study/command_line.hpp parse it (types, ranges, delimiters, choices, the refusal of negative
// unsigned values); the checks after parsing are the bad-input table's (tests/programs). A
// program must return 0 (parsed, or --help) or 2 (refused, one line on stderr); a crash, an
// escaped exception or any other status is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "contact_programs.hpp"
#include "program_entries.hpp"
#include "programs.hpp"
#include "tilth/study/command_line.hpp"

namespace {

using entry = int (*)(int, char**);

int drop(int argc, char** argv) {
  return tilth::study::contact_test_main(tilth::study::contact_test::drop, "tilth-drop-test", argc, argv);
}
int tilt(int argc, char** argv) {
  return tilth::study::contact_test_main(tilth::study::contact_test::tilt, "tilth-tilt-test", argc, argv);
}
int rolling(int argc, char** argv) {
  return tilth::study::contact_test_main(tilth::study::contact_test::rolling, "tilth-rolling-test", argc, argv);
}

struct program {
  const char* name;
  entry run;
};
const program programs[] = {
    {"tilth-impact", tilth_examples::impact::run},
    {"tilth-settle", tilth_examples::settle::run},
    {"tilth-doe", tilth_examples::doe::run},
    {"tilth-contact-curve", tilth_examples::contact_curve::run},
    {"tilth-straw-compression", tilth_examples::straw_compression::run},
    {"tilth-calibrate-straw", tilth_examples::calibrate_straw::run},
    {"tilth-soil-shear", tilth_examples::soil_shear::run},
    {"tilth-drop-test", drop},
    {"tilth-tilt-test", tilt},
    {"tilth-rolling-test", rolling},
    {"tilth-calibrate-contact", tilth::study::calibrate_contact_main},
    {"tilth-bench-settle", tilth::bench::settle_main},
    {"tilth-bench-dense", tilth::bench::dense_main},
    {"tilth-bench-bonded", tilth::bench::bonded_main},
    {"tilth-bench-clumps", tilth::bench::clumps_main},
    {"tilth-direct-shear", tilth_examples::direct_shear::run},  // last: the seeds' first bytes keep their programs
};
constexpr std::size_t program_count = sizeof programs / sizeof programs[0];

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  tilth::study::stop_after_parsing() = true;
  const program& p = programs[data[0] % program_count];
  std::vector<std::string> words{p.name};
  std::string word;
  for (std::size_t k = 1; k < size; ++k) {
    const char c = static_cast<char>(data[k]);
    if (c == '\n') {
      words.push_back(word);
      word.clear();
    } else {
      word += c;
    }
  }
  if (size > 1) words.push_back(word);
  if (words.size() > 64) return 0;  // long lines explore nothing more
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const int status = p.run(static_cast<int>(words.size()), argv.data());
  if (status != 0 && status != 2) std::abort();
  return 0;
}
