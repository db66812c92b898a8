// SPDX-License-Identifier: Apache-2.0
// Heap use of the guidance step, counted at the C level: this executable replaces malloc,
// calloc, realloc, free and the aligned allocators (glibc lets a program do so; the
// replacements forward to glibc's __libc_* entry points). libstdc++'s operator new calls
// malloc, so C++ allocations are counted too, and so are NLopt's, which a counting operator
// new (realtime_test.cpp) cannot see. Counting only while g_counting is set.
#include "mobidock/guidance/mpc.hpp"
#include "mobidock/guidance/wayline_guidance.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
std::atomic<long> g_mallocs{0};  // malloc, calloc, realloc, aligned: every acquisition
std::atomic<long> g_frees{0};
std::atomic<bool> g_counting{false};
inline void countAlloc() {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  countAlloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  countAlloc();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  countAlloc();
  return __libc_realloc(p, n);
}
void free(void* p) {
  if (p != nullptr && g_counting.load(std::memory_order_relaxed)) g_frees.fetch_add(1, std::memory_order_relaxed);
  __libc_free(p);
}
void* memalign(std::size_t a, std::size_t n) {
  countAlloc();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  countAlloc();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  countAlloc();
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace mobidock::guidance {
namespace {

constexpr long kLbfgsMallocsPerSolve = 2;  // per nlopt_optimize call, NLopt 2.7.1 L-BFGS: measured here

struct Counts {
  long mallocs = 0, frees = 0;
};

class CountMallocs {
 public:
  CountMallocs() {
    g_mallocs = 0;
    g_frees = 0;
    g_counting = true;
  }
  ~CountMallocs() { g_counting = false; }
  Counts stop() {
    g_counting = false;
    return {g_mallocs.load(), g_frees.load()};
  }
};

TEST(MallocCount, CounterSeesMallocAndOperatorNew) {
  CountMallocs c;
  void* volatile p = std::malloc(24);  // volatile: the call cannot be elided
  std::free(p);
  int* volatile q = new int(3);
  delete q;
  void* volatile r = std::calloc(4, 8);
  r = std::realloc(r, 64);
  std::free(r);
  const Counts n = c.stop();
  EXPECT_EQ(n.mallocs, 4);  // malloc, operator new (through malloc), calloc, realloc
  EXPECT_EQ(n.frees, 3);
}

/// The paper's approach marched from far away onto the final wayline (as realtime_test.cpp),
/// counted; returns the mallocs per step.
double mallocsPerGuidanceStep(LawType close_range, bool envelope, int* steps_out) {
  GuidanceParams gp = GuidanceParams::paperDefault(Vec3(0, 0, 0.6), close_range);
  gp.envelope.enabled = envelope;
  WaylineGuidance g;
  EXPECT_TRUE(g.configure(gp));
  geo::KinematicState tauv, ds;
  tauv.twist.linear = Vec3(0.5, 0, 0);
  constexpr int kSteps = 301;
  CountMallocs c;
  for (int i = 0; i < kSteps; ++i) {
    const double s = i / 300.0;
    ds.pose.position = (1 - s) * Vec3(-20, 15, 15) + s * Vec3(0, 0, 0.7);
    ds.twist.linear = Vec3(0.4, 0, 0);
    const GuidanceOutput out = g.step(ds, tauv, 0.1);
    EXPECT_TRUE(out.command.isFinite());
  }
  const Counts n = c.stop();
  EXPECT_EQ(n.mallocs, n.frees) << "every malloc inside the step is freed inside it";
  *steps_out = kSteps;
  return static_cast<double>(n.mallocs) / kSteps;
}

TEST(MallocCount, GuidanceStepWithZemAndPidCallsNoMalloc) {
  int steps = 0;
  EXPECT_EQ(mallocsPerGuidanceStep(LawType::kPid, true, &steps), 0.0);
  EXPECT_EQ(mallocsPerGuidanceStep(LawType::kPid, false, &steps), 0.0);
}

// NLopt allocates its work arrays inside nlopt_optimize: this is the figure stated in mpc.hpp
// and docs/guidance.md. The test pins it so that a change (a new NLopt, another algorithm,
// another split) is seen and the documentation follows.
TEST(MallocCount, MpcSolveMallocsAreCountedAndStated) {
  MpcProblem pb;
  pb.r0 = Vec3(1.0, -0.5, 0.3);
  pb.rv0 = Vec3(0.5, 0, 0);
  for (bool split : {true, false}) {
    MpcParams p;
    p.split_axes = split;
    MpcLaw law;
    ASSERT_TRUE(law.configure(p, AttitudeParams{}));
    law.solve(pb);  // warm
    CountMallocs c;
    law.solve(pb);
    const Counts n = c.stop();
    std::printf("[ figures  ] MPC solve (L-BFGS, %s): %ld mallocs, %ld frees\n", split ? "split axes" : "joint", n.mallocs, n.frees);
    EXPECT_EQ(n.mallocs, n.frees);
    EXPECT_EQ(n.mallocs, split ? 3 * kLbfgsMallocsPerSolve : kLbfgsMallocsPerSolve);
  }
  // With the envelope and a docking point, one joint solve.
  const SafetyEnvelopeParams env;
  MpcLaw law;
  ASSERT_TRUE(law.configure(MpcParams{}, AttitudeParams{}, &env));
  pb.has_dock = true;
  pb.q0 = pb.r0;
  pb.qv0 = pb.rv0;
  law.solve(pb);
  CountMallocs c;
  law.solve(pb);
  const Counts n = c.stop();
  std::printf("[ figures  ] MPC solve (L-BFGS, envelope, joint): %ld mallocs\n", n.mallocs);
  EXPECT_EQ(n.mallocs, kLbfgsMallocsPerSolve);
}

TEST(MallocCount, GuidanceStepWithMpcMallocsOnlyInsideNlopt) {
  int steps = 0;
  const double per_step = mallocsPerGuidanceStep(LawType::kMpc, true, &steps);
  std::printf("[ figures  ] guidance step with MPC (envelope on): %.2f mallocs per step over %d steps\n", per_step, steps);
  EXPECT_GT(per_step, 0.0);  // NLopt's; if this ever reads 0, update mpc.hpp and the docs
}

}  // namespace
}  // namespace mobidock::guidance
