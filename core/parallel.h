#pragma once
/// parallelFor: body(i) for every i in [0, n), each exactly once, on `threads` threads (the
/// calling thread is one of them), indices claimed in increasing order. Bodies must write
/// disjoint results (e.g. out[i]); the results do not depend on the thread count. After every
/// thread has ended, the exception of the lowest-numbered failing thread is rethrown.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace exo {

template <class Body>
void parallelFor(std::size_t n, int threads, Body&& body) {
  const std::size_t workers = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), n));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(workers);
  auto work = [&](std::size_t w) {
    try {
      for (std::size_t i; !failed.load() && (i = next++) < n;) body(i);
    } catch (...) {
      errors[w] = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace exo
