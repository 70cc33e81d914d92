#pragma once
// Plots through gnuplot when it is installed; returns false (and plots nothing) otherwise.
// gnuplot is started without a shell (posix_spawnp, the script as its one argument), and every
// path a script names goes through gnuplot_string(), so no file name can break out of its
// quotes (a path with a quote in it used to end the shell's and gnuplot's strings early).
// Plots leave only their PNG: the script (its data inlined as gnuplot datablocks) is written
// to the system's temporary folder and removed, unless keep_plot_scripts() asks to keep it
// beside the PNG as `<png>.gp` (the programs' --keep-plot-scripts).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "tilth/io/atomic_file.hpp"

extern char** environ;

namespace tilth::study {

/// s as a gnuplot single-quoted string: gnuplot reads '' inside one as a quote, and nothing
/// else in it is special.
inline std::string gnuplot_string(std::string_view s) {
  std::string quoted = "'";
  for (const char c : s) {
    if (c == '\'') quoted += '\'';
    quoted += c;
  }
  return quoted + "'";
}
inline std::string gnuplot_string(const std::filesystem::path& p) {
  return gnuplot_string(std::string_view(p.native()));
}
inline std::string gnuplot_string(const char* s) { return gnuplot_string(std::string_view(s)); }
inline std::string gnuplot_string(const std::string& s) { return gnuplot_string(std::string_view(s)); }

/// Whether an executable `gnuplot` is on the PATH (looked up directly, without a shell).
inline bool gnuplot_available() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::istringstream dirs{std::string(path)};
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / "gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return true;
  }
  return false;
}

/// Runs `gnuplot script` and waits (its stderr to /dev/null); true when it exits with status 0.
inline bool run_gnuplot(const std::filesystem::path& script) {
  std::string program = "gnuplot", argument = script.native();
  char* argv[] = {program.data(), argument.data(), nullptr};
  posix_spawn_file_actions_t actions;
  if (::posix_spawn_file_actions_init(&actions) != 0) return false;
  ::posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t child = 0;
  const int spawned = ::posix_spawnp(&child, "gnuplot", &actions, nullptr, argv, environ);
  ::posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return false;
  int status = 0;
  while (::waitpid(child, &status, 0) < 0) {
    if (errno != EINTR) return false;
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

/// Whether plot_png keeps each script beside its PNG (`<png>.gp`, data inlined) for users to
/// re-run or edit; off by default (no scratch files in an output folder).
inline std::atomic<bool>& keep_plot_scripts() {
  static std::atomic<bool> keep{false};
  return keep;
}

/// A gnuplot datablock named `name` ("$data") holding `rows` (a line per row, blank lines kept:
/// they separate the scans of a grid): a plot's data inside its script, not in a file.
inline std::string gnuplot_datablock(std::string_view name, std::string_view rows) {
  std::string block(name);
  block += " << EOD\n";
  block += rows;
  if (!rows.empty() && rows.back() != '\n') block += '\n';
  return block + "EOD\n";
}

/// The viridis colour map at nine stops (matplotlib's table at 0, 1/8, ..., 1).
inline const char* viridis_palette() {
  return "set palette defined (0 '#440154', 1 '#472d7b', 2 '#3b528b', 3 '#2c728e', 4 '#21918c', 5 '#28ae80', "
         "6 '#5ec962', 7 '#addc30', 8 '#fde725')\n";
}

/// Runs a gnuplot script; the PNG is drawn to a temporary and renamed, like every output file.
inline bool plot_png(const std::filesystem::path& png, const std::string& script_body) {
  std::filesystem::path partial = png;
  partial += ".partial";
  std::filesystem::path script = png;
  script += ".gp";
  const bool keep = keep_plot_scripts().load();
  if (!keep) {
    static std::atomic<unsigned> counter{0};
    script = std::filesystem::temp_directory_path() /
             ("tilth-plot-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".gp");
  }
  io::write_file_atomically(script, [&](std::ostream& out) {
    out << "set terminal pngcairo size 900,600 noenhanced\nset output " << gnuplot_string(partial) << '\n'
        << script_body << '\n';
  });
  const bool drawn = gnuplot_available() && run_gnuplot(script);
  std::error_code error;
  if (!keep) std::filesystem::remove(script, error);
  if (!drawn) {
    std::filesystem::remove(partial, error);
    return false;
  }
  std::filesystem::rename(partial, png, error);
  return !error;
}

}  // namespace tilth::study
