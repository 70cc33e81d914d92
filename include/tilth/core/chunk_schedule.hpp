#pragma once
// chunk_schedule: runs f(c) for every chunk c in [0, chunks) on `threads` OpenMP threads.
//
// The threads go in pairs, and each pair shares one contiguous range of the chunks: the even
// thread takes chunks from its front, the odd one from its back, until they meet (an odd
// thread count leaves the last thread a range of its own, taken from the front). Where they
// meet follows the two cores' speeds, pass after pass, so each thread keeps the same spheres
// in its cache from one pass to the next even when one core runs slower than the other - a
// host that throttles a virtual CPU, an efficiency core, a denser region - and that core
// costs the run at most a chunk's time, not half the step. A thread whose range is done then
// takes chunks from the back of the other ranges. Which thread runs a chunk never changes
// what the chunk computes: results depend on the chunks alone.
//
// Why pairs sharing a range rather than a block per thread with stealing from the others'
// backs: a stolen chunk's spheres sit in the other core's cache, and the next pass, run from
// the blocks again, moves them back. Measured, settle n = 20 on two threads (8 chunks of
// 1000 spheres, a thread's block about its core's 1 MiB L2): the threads spent 1.27-1.63x
// the one-thread time in their chunks with blocks, 1.26-1.35x with pairs.
//
// A claim is one atomic compare-and-swap per chunk on the range's (front, back) word, not per
// contact; outside OpenMP builds, or with one thread, the chunks run in order.
#include <algorithm>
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
  /// Range of threads 2r and 2r + 1: chunks [chunks * 2r / threads, chunks * min(2r + 2, threads) / threads).
  template <class F>
  void run([[maybe_unused]] int threads, std::size_t chunks, F f) {
#ifdef _OPENMP
    if (threads > 1 && chunks > 1) {
      const auto team = static_cast<std::size_t>(threads), ranges = (team + 1) / 2;
      claims_.resize(ranges);
      for (std::size_t r = 0; r < ranges; ++r)
        claims_[r].range.store(pack(chunks * 2 * r / team, chunks * std::min(2 * r + 2, team) / team),
                               std::memory_order_relaxed);
      run_parallel(threads, claims_.data(), ranges, f);
      return;
    }
#endif
    for (std::size_t c = 0; c < chunks; ++c) f(c);
  }

 private:
  /// The untaken chunks [front, back) of one range; a cache line of its own.
  struct alignas(64) claim {
    std::atomic<std::uint64_t> range{0};
    claim() = default;
    claim(const claim&) noexcept {}  // scratch, set before every run: a copy starts empty
    claim& operator=(const claim&) noexcept { return *this; }
  };

  static std::uint64_t pack(std::size_t front, std::size_t back) {
    return static_cast<std::uint64_t>(front) << 32 | static_cast<std::uint64_t>(back);
  }

  /// Takes the front or the back chunk of `range`; false when none is left.
  static bool take(claim& range, bool from_front, std::size_t& chunk) {
    std::uint64_t seen = range.range.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint64_t front = seen >> 32, back = seen & 0xffffffffULL;
      if (front >= back) return false;
      const std::uint64_t next = from_front ? pack(front + 1, back) : pack(front, back - 1);
      // Relaxed suffices: the chunk's data is published by the parallel region's closing barrier.
      if (range.range.compare_exchange_weak(seen, next, std::memory_order_relaxed)) {
        chunk = from_front ? front : back - 1;
        return true;
      }
    }
  }

#ifdef _OPENMP
  // Not inlined: the region takes the address of what it shares, which would otherwise make
  // the caller's loops reload their values after every store (see simulation.hpp).
  template <class F>
  [[gnu::noinline]] static void run_parallel(int threads, claim* claims, std::size_t ranges, F f) {
    _Pragma("omp parallel num_threads(threads)") {
      const int me = omp_get_thread_num(), team = omp_get_num_threads();
      std::size_t c = 0;
      // Its own end of its pair's range (more than one role if OpenMP granted fewer threads).
      for (int t = me; t < threads; t += team) {
        const bool even = t % 2 == 0;
        while (take(claims[static_cast<std::size_t>(t) / 2], even, c)) f(c);
      }
      const std::size_t mine = static_cast<std::size_t>(me) / 2;
      for (std::size_t k = 1; k < ranges; ++k) {  // then what the other pairs have left
        claim& other = claims[(mine + k) % ranges];
        while (take(other, false, c)) f(c);
      }
    }
  }
#endif

  std::vector<claim> claims_;
};

}  // namespace tilth
