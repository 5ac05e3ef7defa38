// bus.h's contract: once a reader's ring slots have each held a sample, queueing a sample,
// a real-time input's Fresh (a WaitUntil predicate) and Take allocate nothing. Counted with a
// replacement global operator new (this test binary only), armed on this thread only.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "ftc/dds/node.h"
#include "ftc/dds/translate.h"

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace ftc::bus {
namespace {

TEST(NoAllocation, QueueFreshAndTakeOnTheRealtimePath) {
  Reader<ftc_msgs::Estimate> r(4);
  RealtimeInput<ftc_msgs::Estimate> in(&r, EstimateTopic(2), 2);
  // Warm-up: every slot has held a sample.
  for (long long k = 0; k < 8; ++k) r.Inject(ToMsg(2, k, LeaderEstimate{1.0, 0.0}, 0), k);
  in.Take(7);
  g_allocations = 0;
  g_counting = true;
  bool fresh = true;
  for (long long k = 8; k < 1000; ++k) {
    r.Inject(ToMsg(2, k, LeaderEstimate{1.0, 0.0}, 0), k);
    r.Inject(ToMsg(2, k + 1, LeaderEstimate{1.0, 0.0}, 0), k);  // a neighbour one period ahead
    fresh = fresh && in.Fresh(k) && !in.Fresh(k + 2);
    in.Take(k);
  }
  g_counting = false;
  EXPECT_TRUE(fresh);
  EXPECT_EQ(in.held.sample.step(), 999);
  EXPECT_EQ(g_allocations, 0);
}

// The counter sees allocations (the test above would pass vacuously otherwise).
TEST(NoAllocation, TheCounterCounts) {
  g_allocations = 0;
  g_counting = true;
  const std::optional<std::string> why = Check(ToMsg(3, 1, LeaderEstimate{1.0, 0.0}, 0), 2);
  g_counting = false;
  ASSERT_TRUE(why.has_value());
  EXPECT_GT(g_allocations, 0);
}

}  // namespace
}  // namespace ftc::bus
