// Zero heap allocations per tube-MPC step after setup (Release included).
//
// Two counters, because Eigen's dynamic matrices do not go through operator new: on glibc
// x86-64 Eigen calls std::malloc directly. So this executable replaces
//  - the global operator new/delete (every form), and
//  - malloc/calloc/realloc/free/memalign (forwarding to glibc's __libc_* entry points; symbol
//    interposition makes them catch allocations made inside libtubewalk_runtime too),
// and counts calls while `g_counting` is set. On top, EIGEN_RUNTIME_NO_MALLOC with
// Eigen::internal::set_is_malloc_allowed(false) around the step aborts Debug builds at the
// allocating Eigen call (in Release eigen_assert is compiled out; the counters still prove it).
#define EIGEN_RUNTIME_NO_MALLOC 1

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_new_calls{0};
std::atomic<long> g_malloc_calls{0};
/// TUBEWALK_ALLOC_TRAP=1 aborts at the first counted allocation (run under gdb for the stack).
bool g_trap = false;
void noteAllocation(std::atomic<long>& counter) {
  counter.fetch_add(1, std::memory_order_relaxed);
  if (g_trap) std::abort();
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) noteAllocation(g_malloc_calls);
  return __libc_malloc(n);
}
void* calloc(std::size_t c, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) noteAllocation(g_malloc_calls);
  return __libc_calloc(c, n);
}
void* realloc(void* p, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) noteAllocation(g_malloc_calls);
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) noteAllocation(g_malloc_calls);
  return __libc_memalign(a, n);
}
void free(void* p) { __libc_free(p); }
}

namespace {
void* countedNew(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) noteAllocation(g_new_calls);
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* countedAlignedNew(std::size_t n, std::align_val_t a) {
  if (g_counting.load(std::memory_order_relaxed)) noteAllocation(g_new_calls);
  void* p = __libc_memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return countedNew(n); }
void* operator new[](std::size_t n) { return countedNew(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return countedNew(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return countedNew(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a) { return countedAlignedNew(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return countedAlignedNew(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "drone_fixture.hpp"
#include "test_qp_support.hpp"
#include "tubewalk/core/reference_track.hpp"
#include "tubewalk/runtime/mpc.hpp"

namespace tubewalk::test {
namespace {

struct Window {
  long new_calls = 0;
  long malloc_calls = 0;
};

/// Runs f with both counters on and Eigen's malloc check armed.
template <class F>
Window counted(F&& f) {
  const char* trap = std::getenv("TUBEWALK_ALLOC_TRAP");
  g_trap = trap != nullptr && trap[0] == '1';
  g_new_calls = 0;
  g_malloc_calls = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
  f();
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  return {g_new_calls.load(), g_malloc_calls.load()};
}

TEST(StepAllocations, CountersSeeAllocations) {
  // The counters work: an Eigen dynamic vector and a std::vector are both seen.
  const Window w = counted([] {
    Eigen::internal::set_is_malloc_allowed(true);  // this probe is meant to allocate
    g_trap = false;
    Eigen::VectorXd v(1000);
    v.setZero();
    std::vector<int> s(100);
    s[0] = static_cast<int>(v[0]);
    asm volatile("" : : "r"(s.data()), "r"(v.data()) : "memory");
  });
  EXPECT_GE(w.malloc_calls, 1);  // Eigen → malloc
  EXPECT_GE(w.new_calls, 1);     // std::vector → operator new
}

// With the QP's x_0 screening phase on (the default) and off.
TEST(StepAllocations, NoHeapAllocationPerStepAfterSetup) {
  for (bool per_node : {false, true})
  for (bool screening : {true, false})
  for (core::TerminalMode mode : {core::TerminalMode::kSet, core::TerminalMode::kSoft, core::TerminalMode::kNone}) {
    core::DesignArtifact d = lqrArtifact(3, true, mode);
    if (per_node) makePerNodeTubes(d);  // per-node stage boxes and start offsets (decision 131)
    std::vector<int> walk(40, 0);
    for (std::size_t k = 10; k < 40; ++k) walk[k] = k < 20 ? 1 : 2;
    runtime::TubeMpcOptions options;
    options.qp_screening = screening;
    runtime::TubeMpc mpc(runtime::Scheduler(d, hoverReference(40, walk)), options);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(6), u(2);
    x[1] = 0.2;
    Eigen::VectorXd bad = x;
    bad[3] = std::numeric_limits<double>::quiet_NaN();
    Eigen::VectorXd far = x;
    far[1] = 2.0;  // infeasible tube start: fallback path
    std::vector<runtime::StepResult> results(60);
    const Window w = counted([&] {
      for (long k = 0; k < 60; ++k) {
        const Eigen::VectorXd& meas = k == 15 ? bad : (k == 25 ? far : x);
        results[static_cast<std::size_t>(k)] = mpc.step(k, meas, u);
        x[1] *= 0.9;  // a moving measurement (no allocation: in place)
      }
    });
    EXPECT_EQ(w.new_calls, 0) << "terminal " << core::toString(mode) << ", screening " << screening << ", per node " << per_node;
    EXPECT_EQ(w.malloc_calls, 0) << "terminal " << core::toString(mode) << ", screening " << screening << ", per node " << per_node;
    // The window covered every path: QP solved, invalid measurement, fallback, node switches.
    EXPECT_TRUE(runtime::isUsable(results[0].qp_status));
    EXPECT_EQ(results[15].status, runtime::StepStatus::kInvalidMeasurement);
    EXPECT_EQ(results[25].status, runtime::StepStatus::kFallback);
    EXPECT_EQ(results[5].node, 0);
    EXPECT_EQ(results[12].node, 1);
    EXPECT_EQ(results[30].node, 2);
    EXPECT_EQ(results[50].node, 2);  // held beyond the end of the walk
  }
}

// Picking up a reference from another thread's hand-over (issue 18) inside the loop: one offer
// refused (its splice sample has passed), one adopted, steps before and after: nothing allocated.
TEST(StepAllocations, PickingUpAnOfferedReferenceAllocatesNothing) {
  const core::DesignArtifact d = lqrArtifact(2, true, core::TerminalMode::kSoft);
  const core::Reference base = hoverReference(40);
  runtime::TubeMpc mpc(runtime::Scheduler(d, base));
  core::ReferenceExchange ex(6, 2, 100);
  const core::DesignMap map(d);
  core::Reference next = base;
  for (int k = 40; k < 90; ++k) {
    next.t.push_back(k * kSampleTime);
    next.x.push_back(base.x.back());
    next.u.push_back(base.u.back());
    next.node.push_back(k < 60 ? 0 : 1);
  }
  for (int k = 31; k < 90; ++k) next.x[static_cast<std::size_t>(k)][0] = 1e-3 * (k - 30);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6), u(2);
  std::vector<core::Refusal> why(60, core::Refusal::kNone);
  std::vector<char> adopted(60, 0);
  const auto offer = [&](long ks, std::uint64_t seq) {
    core::ReferenceTrack* t = ex.writable();
    ASSERT_NE(t, nullptr);
    ASSERT_EQ(core::fillTrack(map, d, next, *t), "");
    t->splice_sample = ks;
    t->sequence = seq;
    ex.offer();
  };
  offer(5, 1);  // will be seen at k = 10: too late
  const Window w1 = counted([&] {
    for (long k = 0; k < 20; ++k) {
      bool a = false;
      if (k >= 10) why[static_cast<std::size_t>(k)] = mpc.pickUp(ex, k, &a);
      adopted[static_cast<std::size_t>(k)] = a;
      (void)mpc.step(k, x, u);
    }
  });
  EXPECT_EQ(why[10], core::Refusal::kSplicePassed);
  EXPECT_EQ(ex.answer().state, core::ReferenceExchange::State::kRefused);
  offer(30, 2);
  const Window w2 = counted([&] {
    for (long k = 20; k < 60; ++k) {
      bool a = false;
      why[static_cast<std::size_t>(k)] = mpc.pickUp(ex, k, &a);
      adopted[static_cast<std::size_t>(k)] = a;
      (void)mpc.step(k, x, u);
    }
  });
  EXPECT_EQ(w1.new_calls + w1.malloc_calls, 0);
  EXPECT_EQ(w2.new_calls + w2.malloc_calls, 0);
  EXPECT_TRUE(adopted[20]);
  EXPECT_EQ(why[20], core::Refusal::kNone);
  EXPECT_EQ(mpc.scheduler().length(), 90);
  EXPECT_EQ(mpc.scheduler().xRef(40)[0], 1e-2);
  const core::ReferenceExchange::Answer a = ex.answer();
  EXPECT_EQ(a.state, core::ReferenceExchange::State::kAdopted);
  EXPECT_EQ(a.sample, 20);
  EXPECT_EQ(a.sequence, 2u);
}

// The QP solver alone in single precision (the microcontroller path), dynamic sizes, with the
// active-set polish: cold, shifted and previous warm starts over 30 seeded QPs (soft and
// polytope terminals, fixed and polytope starts) allocate nothing after setup.
TEST(StepAllocations, FloatQpSolveWithPolishAllocatesNothing) {
  using FloatDyn = runtime::StageQp<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
  std::vector<FloatDyn> qps;
  for (unsigned seed = 0; seed < 30; ++seed) qps.push_back(convertQp<FloatDyn>(randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed)));
  runtime::QpSettings fs;
  fs.tolerance = 1e-4;
  fs.max_iterations = 60;
  runtime::QpSolver<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> solver(qps[0].dims, fs);
  int polished = 0, solved = 0;
  const runtime::WarmStart starts[] = {runtime::WarmStart::kCold, runtime::WarmStart::kShifted, runtime::WarmStart::kPrevious};
  const Window w = counted([&] {
    for (std::size_t k = 0; k < qps.size(); ++k) {
      solved += solver.solve(qps[k], starts[k % 3]) == runtime::SolveStatus::kSolved;
      polished += solver.info().polished;
    }
  });
  EXPECT_EQ(w.new_calls, 0);
  EXPECT_EQ(w.malloc_calls, 0);
  EXPECT_EQ(solved, 30);
  EXPECT_GE(polished, 20) << "the window must cover the polish";
}

}  // namespace
}  // namespace tubewalk::test
