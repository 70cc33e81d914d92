#pragma once
// Progress with an ETA on stderr for long runs. On a terminal one line rewrites itself (carriage
// return), at most once a second; written to a file or a pipe that line would grow into one line of
// megabytes, so there each update is a full line, at most every 30 s (and the last one always).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

namespace tilth::study {

/// Whether stderr is a terminal (asked once).
inline bool stderr_is_terminal() {
#if __has_include(<unistd.h>)
  static const bool terminal = isatty(fileno(stderr)) != 0;
  return terminal;
#else
  return false;
#endif
}
/// How often a progress line may be written, and how it starts and ends, for stderr as it is.
inline std::chrono::seconds progress_interval() { return std::chrono::seconds(stderr_is_terminal() ? 1 : 30); }
inline const char* progress_line_start() { return stderr_is_terminal() ? "\r" : ""; }
inline const char* progress_line_end() { return stderr_is_terminal() ? "   " : "\n"; }

class progress_meter {
 public:
  progress_meter(std::string label, std::uint64_t total, bool enabled = true)
      : label_(std::move(label)), total_(total), enabled_(enabled), start_(clock::now()), last_(start_) {}

  void update(std::uint64_t done) {
    if (!enabled_ || finished_) return;
    const auto now = clock::now();
    if (done < total_ && now - last_ < progress_interval()) return;
    last_ = now;
    const double elapsed = seconds(now - start_);
    const double fraction = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    // No ETA before there is progress to extrapolate from (not a misleading 0:00:00).
    const std::string eta = fraction > 0.0 ? clock_text(elapsed * (1.0 - fraction) / fraction) : "-:--:--";
    std::fprintf(stderr, "%s%s %5.1f %%  elapsed %s  ETA %s%s", progress_line_start(), label_.c_str(), 100.0 * fraction,
                 clock_text(elapsed).c_str(), eta.c_str(), progress_line_end());
    if (done >= total_ && stderr_is_terminal()) std::fprintf(stderr, "\n");
    finished_ = done >= total_;  // the last line once
    std::fflush(stderr);
  }

  [[nodiscard]] double elapsed_seconds() const { return seconds(clock::now() - start_); }

 private:
  using clock = std::chrono::steady_clock;
  static double seconds(clock::duration d) { return std::chrono::duration<double>(d).count(); }
  static std::string clock_text(double s) {
    const auto t = static_cast<long>(s + 0.5);
    char text[32];
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    return text;
  }

  std::string label_;
  std::uint64_t total_;
  bool enabled_;
  bool finished_ = false;
  clock::time_point start_, last_;
};

}  // namespace tilth::study
