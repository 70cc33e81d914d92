#pragma once
// chunk_schedule: runs f(c) for every chunk c in [0, chunks) on `threads` OpenMP threads.
//
// The chunks are cut into one contiguous block per thread. Each thread runs its own block
// from the front (so each thread keeps the spheres of the same index range, pass after pass,
// in its cache), then takes the chunks left at the back of the others' blocks. A core that
// runs slower than the others - a host that throttles one virtual CPU, an efficiency core, a
// denser region - so costs the run a chunk's time, not half the step. Which thread runs a
// chunk never changes what the chunk computes: results depend on the chunks alone.
//
// A claim is one atomic compare-and-swap per chunk on the block's (front, back) word, not per
// contact; outside OpenMP builds, or with one thread, the chunks run in order.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace tilth {

class chunk_schedule {
 public:
  /// Block of thread t: chunks [chunks * t / threads, chunks * (t + 1) / threads).
  template <class F>
  void run([[maybe_unused]] int threads, std::size_t chunks, F f) {
#ifdef _OPENMP
    if (threads > 1 && chunks > 1) {
      claims_.resize(static_cast<std::size_t>(threads));
      const auto blocks = static_cast<std::size_t>(threads);
      for (std::size_t t = 0; t < blocks; ++t)
        claims_[t].range.store(pack(chunks * t / blocks, chunks * (t + 1) / blocks), std::memory_order_relaxed);
      run_parallel(threads, claims_.data(), f);
      return;
    }
#endif
    for (std::size_t c = 0; c < chunks; ++c) f(c);
  }

 private:
  /// The untaken chunks [front, back) of one block; a cache line of its own.
  struct alignas(64) claim {
    std::atomic<std::uint64_t> range{0};
    claim() = default;
    claim(const claim&) noexcept {}  // scratch, set before every run: a copy starts empty
    claim& operator=(const claim&) noexcept { return *this; }
  };

  static std::uint64_t pack(std::size_t front, std::size_t back) {
    return static_cast<std::uint64_t>(front) << 32 | static_cast<std::uint64_t>(back);
  }

  /// Takes the front chunk (own block) or the back chunk (another's) of `block`; false when none is left.
  static bool take(claim& block, bool from_front, std::size_t& chunk) {
    std::uint64_t seen = block.range.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint64_t front = seen >> 32, back = seen & 0xffffffffULL;
      if (front >= back) return false;
      const std::uint64_t next = from_front ? pack(front + 1, back) : pack(front, back - 1);
      // Relaxed suffices: the chunk's data is published by the parallel region's closing barrier.
      if (block.range.compare_exchange_weak(seen, next, std::memory_order_relaxed)) {
        chunk = from_front ? front : back - 1;
        return true;
      }
    }
  }

#ifdef _OPENMP
  // Not inlined: the region takes the address of what it shares, which would otherwise make
  // the caller's loops reload their values after every store (see simulation.hpp).
  template <class F>
  [[gnu::noinline]] static void run_parallel(int threads, claim* claims, F f) {
    _Pragma("omp parallel num_threads(threads)") {
      const int me = omp_get_thread_num(), team = omp_get_num_threads();
      std::size_t c = 0;
      for (int t = me; t < threads; t += team)  // own blocks (more than one if OpenMP granted fewer threads)
        while (take(claims[t], true, c)) f(c);
      for (int k = 1; k < threads; ++k) {  // then what the others have left
        claim& other = claims[(me + k) % threads];
        while (take(other, false, c)) f(c);
      }
    }
  }
#endif

  std::vector<claim> claims_;
};

}  // namespace tilth
