// parallelFor: every index exactly once whatever the thread count, and a failure is rethrown
// on the calling thread after every worker has ended.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "core/parallel.h"

namespace {

TEST(ParallelFor, EveryIndexRunsExactlyOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    for (std::size_t n : {0u, 1u, 5u, 100u}) {
      std::vector<std::atomic<int>> hits(n);
      exo::parallelFor(n, threads, [&](std::size_t i) { ++hits[i]; });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i].load(), 1) << "n " << n << " threads " << threads;
    }
  }
}

TEST(ParallelFor, ResultsDoNotDependOnTheThreadCount) {
  auto run = [](int threads) {
    std::vector<double> out(257);
    exo::parallelFor(out.size(), threads, [&](std::size_t i) { out[i] = std::sqrt(static_cast<double>(i)) * 1.5; });
    return out;
  };
  EXPECT_EQ(run(1), run(2));
  EXPECT_EQ(run(1), run(5));
}

TEST(ParallelFor, AFailureIsRethrownAndStopsHandingOutWork) {
  std::atomic<int> ran{0};
  // Index 0 (claimed first) fails at once; the others take 1 ms each.
  EXPECT_THROW(exo::parallelFor(200, 2,
                                [&](std::size_t i) {
                                  ++ran;
                                  if (i == 0) throw std::runtime_error("job 0 failed");
                                  std::this_thread::sleep_for(std::chrono::milliseconds(1));
                                }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 200);  // the remaining indices were not started
}

}  // namespace
