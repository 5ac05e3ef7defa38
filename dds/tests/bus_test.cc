// Two participants in one process on loopback: samples arrive, partitions isolate runs, and a
// keyed topic with more than 10 instances does not stall (Fast DDS's default limit, notes).
#include "ftc/dds/bus.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <set>
#include <thread>

#include "ftc/dds/node.h"
#include "ftc/dds/translate.h"

namespace ftc::bus {
namespace {

using Clock = std::chrono::steady_clock;

BusOptions Options(const std::string& partition) {
  BusOptions o;
  o.domain = 200 + static_cast<int>(::getpid() % 30);
  o.partition = partition;
  o.max_participants = 8;
  return o;
}

template <typename W, typename R>
bool WaitMatched(Bus& bus, W& w, R& r) {
  return bus.WaitUntil(Clock::now() + std::chrono::seconds(10), [&] { return w.Matched() >= 1 && r.Matched() >= 1; }) ||
         (w.Matched() >= 1 && r.Matched() >= 1);
}

TEST(Bus, LockstepSamplesArriveInOrder) {
  Bus a(Options("bus-test"));
  Bus b(Options("bus-test"));
  auto w = a.MakeWriter<ftc_msgs::Estimate>("t/est", Qos::kLockstep);
  auto r = b.MakeReader<ftc_msgs::Estimate>("t/est", Qos::kLockstep);
  for (int i = 0; i < 200 && (w->Matched() < 1 || r->Matched() < 1); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(w->Matched(), 1);
  for (long long k = 0; k < 20; ++k) ASSERT_TRUE(w->Write(ToMsg(1, k, LeaderEstimate{0.5 * static_cast<double>(k), 1.0}, WallClockNs())));
  ASSERT_TRUE(b.WaitUntil(Clock::now() + std::chrono::seconds(10), [&] { return r->queue.size() >= 20; }));
  auto lock = b.Lock();
  for (long long k = 0; k < 20; ++k) {
    ftc_msgs::Estimate e;
    ASSERT_TRUE(TakePeriod(*r, k, &e));
    EXPECT_EQ(e.xhat(), 0.5 * static_cast<double>(k));
  }
  lock.unlock();
  b.Shutdown();
  a.Shutdown();
}

TEST(Bus, PartitionsIsolateRuns) {
  Bus a(Options("run-A"));
  Bus b(Options("run-B"));
  auto w = a.MakeWriter<ftc_msgs::Control>("t/control", Qos::kLockstep);
  auto r = b.MakeReader<ftc_msgs::Control>("t/control", Qos::kLockstep);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(w->Matched(), 0);
  EXPECT_EQ(r->Matched(), 0);
  b.Shutdown();
  a.Shutdown();
}

TEST(Bus, KeyedStatusHoldsMoreThanTenAgents) {
  Bus a(Options("bus-status"));
  Bus b(Options("bus-status"));
  constexpr int kAgents = 25;
  auto w = a.MakeWriter<ftc_msgs::AgentStatus>("t/status", Qos::kStatus, kAgents);
  auto r = b.MakeReader<ftc_msgs::AgentStatus>("t/status", Qos::kStatus, kAgents);
  for (int i = 0; i < 200 && (w->Matched() < 1 || r->Matched() < 1); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(r->Matched(), 1);
  for (int agent = 0; agent < kAgents; ++agent) {
    ftc_msgs::AgentStatus s;
    s.agent(static_cast<std::uint32_t>(agent));
    s.state(1);
    ASSERT_TRUE(w->Write(s)) << agent;
  }
  std::set<unsigned> seen;
  b.WaitUntil(Clock::now() + std::chrono::seconds(10), [&] {
    while (!r->queue.empty()) {
      seen.insert(r->queue.front().agent());
      r->queue.pop_front();
      r->source_ns.pop_front();
    }
    return seen.size() == kAgents;
  });
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(kAgents));
  b.Shutdown();
  a.Shutdown();
}

}  // namespace
}  // namespace ftc::bus
