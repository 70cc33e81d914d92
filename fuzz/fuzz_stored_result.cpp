// libFuzzer harness: the programs' run caches (study/stored_result.hpp) on arbitrary bytes, with
// the members each program reads: tilth-calibrate-straw (critical_load_N), tilth-soil-shear (the
// strengths and stresses its summary reads), the contact tests (parameter, seed, response,
// reason, details). The key is the document's own (so mutations reach the member checks). A file
// is either refused (nothing) or every member then reads as the program reads it; any exception
// is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "tilth/study/stored_result.hpp"

namespace {
using member = tilth::study::stored_member;
using json = nlohmann::ordered_json;

json own_key(std::string_view text, const char* name) {
  const json j = json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_object() && j.contains(name)) return j.at(name);
  return json("no key");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    if (const auto j = tilth::study::parse_stored_result(text, "key", own_key(text, "key"),
                                                         {{"critical_load_N", member::kind::number}}))
      (void)j->at("critical_load_N").get<double>();
    if (const auto j = tilth::study::parse_stored_result(text, "settings_key", own_key(text, "settings_key"),
                                                         {{"normal_stress_Pa", member::kind::number},
                                                          {"shear_strength_Pa", member::kind::number},
                                                          {"mean_lid_stress_during_shear_Pa", member::kind::number}})) {
      (void)(*j)["mean_lid_stress_during_shear_Pa"].get<double>();
      (void)(*j)["shear_strength_Pa"].get<double>();
      json copy = *j;
      copy.erase("settings_key");
    }
    if (const auto j = tilth::study::parse_stored_result(text, "settings_key", own_key(text, "settings_key"),
                                                         {{"parameter", member::kind::number},
                                                          {"seed", member::kind::count},
                                                          {"response", member::kind::number_or_null},
                                                          {"reason", member::kind::string_if_present},
                                                          {"details", member::kind::object_or_array}})) {
      (void)j->at("parameter").get<double>();
      (void)j->at("seed").get<std::uint64_t>();
      if (!j->at("response").is_null()) (void)j->at("response").get<double>();
      (void)j->value("reason", std::string());
      const json details = j->at("details");
      (void)details.dump();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exception from a stored result: %s\n", e.what());
    std::abort();
  }
  return 0;
}
