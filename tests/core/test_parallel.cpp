// parallelFor: every index exactly once whatever the thread count, on as many threads as asked,
// and a failure is rethrown on the calling thread after every worker has ended.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>
#include <thread>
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

// The thread count is honoured: with `threads` workers (at most n), the first `workers` bodies
// run at the same time on that many distinct threads, the calling thread one of them. Each of
// them waits until all have arrived, so a pool smaller than asked (or a serial loop) leaves the
// wait unmet; the 60 s deadline only keeps such a failure from hanging the suite.
TEST(ParallelFor, RunsOnTheRequestedNumberOfThreadsTheCallerIncluded) {
  const std::size_t n = 6;
  for (int threads : {1, 2, 3, 8}) {
    const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(threads), n);
    std::mutex m;
    std::condition_variable cv;
    std::size_t arrived = 0;
    bool allMet = true;
    std::set<std::thread::id> ids;
    exo::parallelFor(n, threads, [&](std::size_t i) {
      std::unique_lock<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
      if (i >= workers) return;
      ++arrived;
      cv.notify_all();
      allMet &= cv.wait_for(lock, std::chrono::seconds(60), [&] { return arrived == workers; });
    });
    EXPECT_TRUE(allMet) << threads << " threads: the first " << workers << " bodies did not run together";
    EXPECT_EQ(ids.size(), workers) << threads << " threads";
    EXPECT_EQ(ids.count(std::this_thread::get_id()), 1u) << threads << " threads";
  }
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
