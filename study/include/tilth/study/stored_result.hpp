#pragma once
// The programs' run caches: a finished run leaves its result as a JSON file, and a later run
// with the same settings reads it back instead of simulating again. A file is used only when it
// parses as an object, its key member equals the run's key, and every member the program reads
// has the type it reads it as; anything else - a damaged, truncated, hand-edited or foreign
// file - is not an error but a run to simulate again. Never throws on the file's content.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace tilth::study {

/// A member the program reads from a stored result, and as what.
struct stored_member {
  enum class kind { number, count, number_or_null, string_if_present, object_or_array };
  const char* name;
  kind type;
};

/// Whether member m of object j has the type the program reads it as.
inline bool member_fits(const nlohmann::ordered_json& j, const stored_member& m) {
  const auto found = j.find(m.name);
  if (found == j.end()) return m.type == stored_member::kind::string_if_present;
  const auto& v = *found;
  switch (m.type) {
    case stored_member::kind::number:
      return v.is_number() && std::isfinite(v.get<double>());
    case stored_member::kind::count:
      return v.is_number_unsigned();
    case stored_member::kind::number_or_null:
      return v.is_null() || (v.is_number() && std::isfinite(v.get<double>()));
    case stored_member::kind::string_if_present:
      return v.is_string();
    case stored_member::kind::object_or_array:
      return v.is_object() || v.is_array();
  }
  return false;
}

/// The stored result in `text` if it is one for `key` (member `key_member`, compared as written)
/// with every member of `members` as the program reads it; otherwise nothing.
inline std::optional<nlohmann::ordered_json> parse_stored_result(std::string_view text, const char* key_member,
                                                                 const nlohmann::ordered_json& key,
                                                                 std::initializer_list<stored_member> members) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  const auto stored_key = j.find(key_member);
  if (stored_key == j.end() || *stored_key != key) return std::nullopt;
  for (const stored_member& m : members)
    if (!member_fits(j, m)) return std::nullopt;
  return j;
}

/// The same for the file at `path` (nothing if it is missing or unreadable).
inline std::optional<nlohmann::ordered_json> read_stored_result(const std::filesystem::path& path,
                                                                const char* key_member,
                                                                const nlohmann::ordered_json& key,
                                                                std::initializer_list<stored_member> members) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return std::nullopt;
  return parse_stored_result(text, key_member, key, members);
}

}  // namespace tilth::study
