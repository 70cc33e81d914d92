// chunk_schedule runs every chunk exactly once, whatever the thread and chunk counts, also
// when one chunk is far slower than the rest (so the other thread takes the rest of the range).
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include "tilth/core/chunk_schedule.hpp"

TEST_SUITE("unit") {
  TEST_CASE("chunk_schedule runs each chunk exactly once") {
    tilth::chunk_schedule schedule;
    for (const int threads : {1, 2, 3, 5})
      for (const std::size_t chunks : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{7},
                                       std::size_t{64}, std::size_t{1000}}) {
        CAPTURE(threads);
        CAPTURE(chunks);
        for (int repeat = 0; repeat < 3; ++repeat) {  // the same schedule object, reused as the engine does
          std::vector<std::atomic<int>> runs(chunks);
          schedule.run(threads, chunks, [&runs](std::size_t c) { runs[c].fetch_add(1, std::memory_order_relaxed); });
          std::size_t once = 0;
          for (const std::atomic<int>& r : runs) once += r.load() == 1 ? 1 : 0;
          CHECK(once == chunks);
        }
      }
  }

  TEST_CASE("chunk_schedule finishes every chunk when the first one is slow") {
    tilth::chunk_schedule schedule;
    std::vector<std::atomic<int>> runs(16);
    schedule.run(2, runs.size(), [&runs](std::size_t c) {
      if (c == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      runs[c].fetch_add(1, std::memory_order_relaxed);
    });
    for (const std::atomic<int>& r : runs) CHECK(r.load() == 1);
  }
}
