#pragma once
// Where tests write their scratch files: the system temporary folder, named by process so
// that parallel runs (release and sanitize) never share a file, never the working tree.
#include <unistd.h>
#include <filesystem>
#include <string>

namespace tilth_test {
inline std::string scratch(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tilth-" + std::to_string(::getpid()) + "-" + name)).string();
}
}  // namespace tilth_test
