// The inference path (Policy::act) must not allocate once its workspace is sized: it runs in a
// controller's real-time loop. malloc itself is interposed (glibc's __libc_malloc does the work)
// so both operator new and Eigen's allocator (which calls std::malloc) are counted. Under ASan or
// TSan malloc belongs to the sanitizer's allocator (memory from __libc_malloc freed through it
// crashes), so there the count comes from the sanitizer's allocation hook instead.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "core/rng.h"
#include "learning/policy.h"

namespace {
std::atomic<long> g_allocations{0};
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
// Exported by libasan and libtsan (sanitizer/allocator_interface.h, which GCC 12 does not ship).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void countAllocation(const volatile void*, std::size_t) { g_allocations.fetch_add(1, std::memory_order_relaxed); }
void ignoreFree(const volatile void*) {}
const int g_hooksInstalled = __sanitizer_install_malloc_and_free_hooks(countAllocation, ignoreFree);
}  // namespace
#else
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(a, b);
}
#endif

namespace exo::learning {
namespace {

TEST(PolicyInference, ActDoesNotAllocateAfterTheFirstCall) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  ASSERT_NE(g_hooksInstalled, 0) << "the sanitizer refused the allocation hook";
#endif
  NetworkSpec s;
  s.inputDim = 20;
  s.window = 16;
  s.actionDim = 3;
  s.lstmHidden = 32;
  s.dense = {32};
  const Policy p(ActorCritic<double>(s, 1), RunningNormalizer(20),
                 ActionMap({{BoundKind::kSoftplus, 0, 0},
                            {BoundKind::kSoftplus, 0, 0},
                            {BoundKind::kSigmoid, 1, 3}}),
                 {});
  Policy::Workspace ws;
  Eigen::MatrixXd w = Eigen::MatrixXd::Random(20, 16);
  Eigen::VectorXd a(3);
  p.act(w, ws, a);  // sizes the workspace
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) {
    w(k % 20, k % 16) += 0.01;
    p.act(w, ws, a);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(a.allFinite());
  // The same through an ObservationWindow fed frame by frame, as a controller does.
  ObservationWindow window(20, 16);
  Eigen::VectorXd frame = Eigen::VectorXd::Random(20);
  window.push(frame);
  p.act(window, ws, a);
  const long before2 = g_allocations.load();
  for (int k = 0; k < 40; ++k) {
    frame[k % 20] += 0.1;
    window.push(frame);
    p.act(window, ws, a);
  }
  EXPECT_EQ(g_allocations.load() - before2, 0);
  EXPECT_EQ(window.validFrames(), 16);
  // The counter sees Eigen's allocations (so the zero above can fail).
  const long c0 = g_allocations.load();
  Eigen::VectorXd v = Eigen::VectorXd::Random(1000);
  EXPECT_GT(g_allocations.load(), c0);
  EXPECT_TRUE(v.allFinite());
}

}  // namespace
}  // namespace exo::learning
