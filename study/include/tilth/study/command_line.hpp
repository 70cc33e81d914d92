#pragma once
// The programs' command line, parsed as CLI11_PARSE does with two rules of this project: an
// unsigned option refuses a negative value (CLI11 reads "-1" into an unsigned option as
// 2^64 - 1, so `--steps -1` ran for ever), and bad input exits with status 2, as every other
// refused input does (CLI11's own codes are 100-120). --help still exits 0.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstddef>
#include <initializer_list>
#include <iostream>
#include <string>
#include <string_view>

#include "tilth/study/gnuplot.hpp"

namespace tilth::study {

/// Refuses a value written with a minus sign: "Value -1 is negative (valid: 0 or more)".
inline CLI::Validator not_negative() {
  return CLI::Validator(
      [](const std::string& value) {
        const std::size_t first = value.find_first_not_of(" \t");
        return first != std::string::npos && value[first] == '-' ? "Value " + value + " is negative (valid: 0 or more)"
                                                                 : std::string();
      },
      "", "not negative");
}

/// Adds a non-negative check to every unsigned option of `app` and of its subcommands (CLI11
/// names their type UINT, with any check's description after it).
inline void refuse_negative_unsigned(CLI::App& app) {
  for (CLI::Option* option : app.get_options())
    if (option->get_type_name().rfind("UINT", 0) == 0) option->check(not_negative());
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_negative_unsigned(*sub);
}

/// --keep-plot-scripts, for the programs that plot: keep each PNG's gnuplot script beside it.
inline void add_plot_options(CLI::App& app) {
  app.add_flag_callback(
      "--keep-plot-scripts", [] { keep_plot_scripts() = true; },
      "keep each PNG's gnuplot script beside it (<png>.gp, its data inlined) to re-run or edit");
}

/// The options given on the command line, as "--name=value ..." in the order of their
/// declaration, leaving out `ignored` (those that do not change the result: where it goes,
/// progress, checkpoint timing). Two runs with one key ran with the same options.
inline std::string options_key(const CLI::App& app, std::initializer_list<std::string_view> ignored) {
  std::string key;
  for (const CLI::Option* option : app.get_options()) {
    if (option->count() == 0) continue;
    const std::string name = option->get_name();
    bool skip = false;
    for (const std::string_view i : ignored) skip = skip || name == i;
    if (skip) continue;
    key += name;
    for (const std::string& value : option->results()) key += "=" + value;
    key += ' ';
  }
  return key;
}

/// Set by the command-line fuzz harness (fuzz/fuzz_command_line.cpp): parse_command_line then
/// ends the program after a successful parse (status 0), so the programs' own option sets are
/// fuzzed without running a simulation. Never set by the programs.
inline bool& stop_after_parsing() {
  static bool stop = false;
  return stop;
}

/// Parses the command line. Returns -1 to go on, else the status to exit with: 0 after --help,
/// 2 after bad input (CLI11's message, naming the option and its value, on one line of stderr).
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
#ifdef SIGXFSZ
  // Past a file size limit (ulimit -f) a write fails with EFBIG, reported like a full disk,
  // instead of the signal killing the program half way through a file.
  std::signal(SIGXFSZ, SIG_IGN);
#endif
  refuse_negative_unsigned(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help: the help on stdout
    // One line, as every refused input of the programs (CLI11's exit() adds a second).
    const std::string name = app.get_name();
    std::cerr << name.substr(name.find_last_of('/') + 1) << ": " << e.what() << " (see --help)\n";
    return 2;
  }
  return stop_after_parsing() ? 0 : -1;
}

}  // namespace tilth::study
