#pragma once
// Plots through gnuplot when it is installed; returns false (and plots nothing) otherwise.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tilth/io/atomic_file.hpp"

namespace tilth::io {

inline bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

/// Runs a gnuplot script (kept beside the PNG as `<png>.gp` so users can re-run or edit it).
/// The PNG is drawn to a temporary and renamed, like every output file.
inline bool plot_png(const std::filesystem::path& png, const std::string& script_body) {
  std::filesystem::path script = png;
  script += ".gp";
  std::filesystem::path partial = png;
  partial += ".partial";
  write_file_atomically(script, [&](std::ostream& out) {
    out << "set terminal pngcairo size 900,600 noenhanced\nset output '" << partial.string() << "'\n"
        << script_body << '\n';
  });
  if (!gnuplot_available()) return false;
  const std::string command = "gnuplot '" + script.string() + "' 2>/dev/null";
  if (std::system(command.c_str()) != 0) return false;
  std::error_code error;
  std::filesystem::rename(partial, png, error);
  return !error;
}

}  // namespace tilth::io
