#pragma once
// Reproducible random numbers: std::mt19937_64 is fully specified by the standard, and the
// conversion to doubles is ours (std::uniform_real_distribution is implementation-defined),
// so the same seed gives the same numbers with every compiler and library.
#include <cstdint>
#include <random>

namespace tilth {

class random_stream {
 public:
  explicit random_stream(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// The engine's state through a checkpoint archive (io/checkpoint.hpp).
  template <class Archive>
  void checkpoint(Archive& a) {
    a(engine_);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace tilth
