// bus.h's contract: once a reader's ring slots have each held a sample, queueing a sample,
// a real-time input's Fresh (a WaitUntil predicate) and Take allocate nothing. Counted with a
// replacement global operator new (this test binary only), armed on this thread only.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "ftc/dds/node.h"
#include "ftc/dds/translate.h"
#include "ftc/loop_stats.h"

// GCC inlines this file's operator new (malloc) and delete (free) into the standard library's
// containers and then takes free() of new's pointer for a mismatch: it is this replacement's
// own pair.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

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

// A real-time loop's statistics, once reserved for the run's periods, allocate nothing in a
// period after the first (which makes each input's entry): a vector that grows inside the loop
// faults in its new pages in one period (loop_stats.h).
TEST(NoAllocation, LoopStatsReservedForTheRunGrowNothingInTheLoop) {
  constexpr std::size_t kPeriods = 5000;
  LoopStats stats;
  stats.Reserve(kPeriods);
  const std::string inputs[] = {"ftc/plant/1", "ftc/leader", "ftc/est/2"};
  for (const auto& name : inputs) stats.Input(name, 10.0, LoopStats::InputStatus::kOnTime);
  stats.Period(1.0, 2.0, 3.0, false);
  g_allocations = 0;
  g_counting = true;
  for (std::size_t k = 1; k < kPeriods; ++k) {
    for (const auto& name : inputs) {
      stats.Input(name, 10.0, LoopStats::InputStatus::kOnTime);
      stats.Transit(name, 5.0);  // a sample held for the first time
    }
    stats.Period(1.0, 2.0, 3.0, false);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0);
}

// The same with late and missing inputs, links that drop and come back, and a follower cut off
// and back: a period that accounts them allocates nothing either (the names of the late inputs
// are rendered only for timeline.csv, after the run). The timeline names them, period by period.
TEST(NoAllocation, LateAndMissingInputsAllocateNothing) {
  constexpr std::size_t kPeriods = 3000;
  using S = LoopStats::InputStatus;
  LoopStats stats;
  stats.Reserve(kPeriods);
  const std::string inputs[] = {"ftc/plant/1", "ftc/leader", "ftc/est/2"};
  for (const auto& name : inputs) stats.Input(name, 10.0, S::kOnTime);
  stats.Period(1.0, 2.0, 3.0, false);
  g_allocations = 0;
  g_counting = true;
  for (std::size_t k = 1; k < kPeriods; ++k) {
    // est/2 missing in 10 periods of every 40 (an outage each time), the leader late in every
    // third, the plant on time; the follower cut off while both are out.
    const bool est_out = k % 40 < 10;
    const bool leader_late = k % 3 == 0;
    stats.Input(inputs[0], 10.0, S::kOnTime);
    stats.Input(inputs[1], 900.0, leader_late ? (est_out ? S::kMissing : S::kLate) : S::kOnTime);
    stats.Input(inputs[2], 10.0, est_out ? S::kMissing : S::kOnTime);
    (void)stats.Isolated(est_out && leader_late);
    stats.Period(1.0, 2.0, 3.0, true);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0);
  const std::string csv = stats.TimelineCsv();
  EXPECT_NE(csv.find("\n12,1.0,2.0,3.0,ftc/leader\n"), std::string::npos);            // late
  EXPECT_NE(csv.find("\n41,1.0,2.0,3.0,ftc/est/2\n"), std::string::npos);             // missing
  EXPECT_NE(csv.find("\n42,1.0,2.0,3.0,ftc/leader ftc/est/2\n"), std::string::npos);  // both, in order
  EXPECT_NE(csv.find("\n13,1.0,2.0,3.0,\n"), std::string::npos);                      // none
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
