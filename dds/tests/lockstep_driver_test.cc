// LockstepDriver (node.h): periods are stepped on the agent's own thread (the one in Run),
// never on a DDS delivery thread, each exactly once and in order, never two at a time; a missing input ends the run as
// failed after the input timeout, naming what is missing; STOP ends it as stopped. A peer
// participant in this process writes the inputs and the run control, as the agents and the
// orchestrator do.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "ftc/dds/node.h"
#include "ftc/dds/translate.h"

namespace ftc::bus {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kTopic = "t/driver";
constexpr const char* kOwnTopic = "t/driver-own";

/// lossy: a network model that may lose datagrams (it loses none: 1e-12), so lock-step data is
/// best effort and repaired by the agents' resends (LockstepResends), as on a real network.
BusOptions Options(bool lossy = false) {
  BusOptions o;
  o.domain = 170 + static_cast<int>(::getpid() % 30);
  o.partition = "driver-test-" + std::to_string(::getpid());
  o.max_participants = 16;
  if (lossy) o.network.loss = 1e-12;
  return o;
}

/// One agent (NodeRuntime + an input reader) and a peer that writes its inputs and commands.
struct Fixture {
  explicit Fixture(double input_timeout_s, bool lossy = false)
      : rt(NodeOpts(input_timeout_s, lossy), 1, "follower-1", 3), peer(Options(lossy)) {
    in = rt.MakeReader<ftc_msgs::Estimate>(kTopic, Qos::kLockstep);      // the agent's input: the driver hooks it
    own = rt.MakeWriter<ftc_msgs::Estimate>(kOwnTopic, Qos::kLockstep);  // the agent's output
    out = peer.MakeWriter<ftc_msgs::Estimate>(kTopic, Qos::kLockstep);
    own_in = peer.MakeReader<ftc_msgs::Estimate>(kOwnTopic, Qos::kLockstep);
    control = peer.MakeWriter<ftc_msgs::RunControl>(kRunControlTopic, Qos::kCommand);
    status = peer.MakeReader<ftc_msgs::AgentStatus>(kStatusTopic, Qos::kStatus, 4);
    for (int i = 0; i < 200 && !AllMatched(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  /// Both ends of every topic have matched. A writer's match alone is not enough: where lock-step
  /// data is best effort (lossy), a reader drops the samples of a writer it has not matched yet,
  /// and under load it may match tens of ms after the writer did (CI once saw 8 of 15 copies).
  bool AllMatched() const {
    return in->Matched() >= 1 && own->Matched() >= 1 && out->Matched() >= 1 && own_in->Matched() >= 1 &&
           control->Matched() >= 1 && status->Matched() >= 1;
  }
  ~Fixture() {
    rt.bus().Shutdown();
    peer.Shutdown();
  }
  static NodeOptions NodeOpts(double input_timeout_s, bool lossy) {
    NodeOptions o;
    o.run_dir = std::filesystem::temp_directory_path().string();
    o.bus = Options(lossy);
    o.input_timeout_s = input_timeout_s;
    return o;
  }
  void Stop() {
    ftc_msgs::RunControl m;
    m.command(static_cast<unsigned>(Command::kStop));
    m.seq(1);
    control->Write(m);
  }
  /// The messages of every status report the peer received so far.
  std::string StatusMessages() {
    std::string all;
    auto lock = peer.Lock();
    for (std::size_t i = 0; i < status->size(); ++i) all += (*status)[i].sample.message() + "\n";
    return all;
  }
  /// How many copies of the agent's output the peer received so far.
  std::size_t OwnReceived() {
    auto lock = peer.Lock();
    return own_in->size();
  }
  NodeRuntime rt;
  Bus peer;
  std::unique_ptr<Reader<ftc_msgs::Estimate>> in;
  std::unique_ptr<Writer<ftc_msgs::Estimate>> own;
  std::unique_ptr<Writer<ftc_msgs::Estimate>> out;
  std::unique_ptr<Reader<ftc_msgs::Estimate>> own_in;
  std::unique_ptr<Writer<ftc_msgs::RunControl>> control;
  std::unique_ptr<Reader<ftc_msgs::AgentStatus>> status;
};

/// Takes the sample of the driver's period from the fixture's input and moves the period on;
/// false when it has not arrived (a LockstepDriver step's usual shape).
/// The driver's `ready`: the input of period k is there (under the bus mutex).
std::function<bool(long long)> InputReady(Fixture& f) {
  return [&f](long long k) { return HasPeriod(*f.in, k); };
}

bool TakeNext(Fixture& f, LockstepDriver& d, ftc_msgs::Estimate* e) {
  {
    auto lock = f.rt.bus().Lock();
    if (!TakePeriod(*f.in, d.period(), e)) return false;
  }
  d.SetPeriod(e->step() + 1);
  return true;
}

TEST(LockstepDriver, StepsEveryPeriodOnceInOrderOnTheAgentsOwnThread) {
  Fixture f(10.0);
  ASSERT_TRUE(f.AllMatched());
  constexpr long long kLast = 99;
  std::vector<long long> stepped;
  std::set<std::thread::id> threads;
  std::atomic<int> inside{0};
  std::atomic<bool> overlapped{false};
  LockstepDriver* driver = nullptr;
  LockstepDriver d(
      f.rt,
      [&] {
        if (inside.fetch_add(1) != 0) overlapped = true;
        ftc_msgs::Estimate e;
        bool took = false;
        {
          auto lock = f.rt.bus().Lock();
          took = TakePeriod(*f.in, driver->period(), &e);
        }
        if (took) {
          stepped.push_back(e.step());
          threads.insert(std::this_thread::get_id());
          driver->SetPeriod(e.step() + 1);
        }
        inside.fetch_sub(1);
        if (took && e.step() == kLast) return driver->Done(kLast);
        return took;
      },
      InputReady(f), [](long long) { return std::string(kTopic); });
  driver = &d;
  std::atomic<bool> done_writing{false};
  std::thread writer([&] {
    for (long long k = 0; k <= kLast; ++k) {
      (void)f.out->Write(ToMsg(2, k, LeaderEstimate{0.0, 0.0}, WallClockNs()));
      if (k % 10 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    done_writing = true;
  });
  // STOP once the run is done (Finish lingers for it), from a thread of its own.
  std::thread stopper([&] {
    while (f.StatusMessages().empty() || d.period() <= kLast)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    f.Stop();
  });
  const int rc = d.Run();
  writer.join();
  stopper.join();
  EXPECT_EQ(rc, kExitDone);
  ASSERT_EQ(stepped.size(), static_cast<std::size_t>(kLast + 1));
  for (long long k = 0; k <= kLast; ++k) EXPECT_EQ(stepped[static_cast<std::size_t>(k)], k);
  EXPECT_FALSE(overlapped.load());
  // Every period on the thread that ran the driver: none on a DDS delivery thread.
  EXPECT_EQ(threads, std::set<std::thread::id>{std::this_thread::get_id()});
}

TEST(LockstepDriver, AMissingInputFailsAfterTheTimeoutNamingIt) {
  Fixture f(0.5);
  ASSERT_TRUE(f.AllMatched());
  LockstepDriver* driver = nullptr;
  LockstepDriver d(
      f.rt,
      [&] {
        ftc_msgs::Estimate e;
        return TakeNext(f, *driver, &e);
      },
      InputReady(f), [](long long) { return std::string("follower 2's estimate"); });
  driver = &d;
  for (long long k = 0; k < 3; ++k) (void)f.out->Write(ToMsg(2, k, LeaderEstimate{0.0, 0.0}, WallClockNs()));
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    f.Stop();
  });
  const auto t = Clock::now();
  const int rc = d.Run();
  const double took = std::chrono::duration<double>(Clock::now() - t).count();
  stopper.join();
  EXPECT_EQ(rc, kExitFailed);
  EXPECT_EQ(d.period(), 3);
  EXPECT_GE(took, 0.5);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_NE(f.StatusMessages().find("no input from follower 2's estimate for period 3 within 0.5"), std::string::npos)
      << f.StatusMessages();
}

TEST(LockstepDriver, StopEndsTheRunAndNoPeriodIsSteppedAfter) {
  Fixture f(10.0);
  ASSERT_TRUE(f.AllMatched());
  std::atomic<long long> steps_after_stop{0};
  std::atomic<bool> stopped{false};
  LockstepDriver* driver = nullptr;
  LockstepDriver d(
      f.rt,
      [&] {
        ftc_msgs::Estimate e;
        if (!TakeNext(f, *driver, &e)) return false;
        if (stopped.load()) ++steps_after_stop;
        return true;
      },
      InputReady(f), [](long long) { return std::string(kTopic); });
  driver = &d;
  (void)f.out->Write(ToMsg(2, 0, LeaderEstimate{0.0, 0.0}, WallClockNs()));
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    f.Stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stopped = true;  // Run has returned by now, or is about to: deliveries below must not step
  });
  const int rc = d.Run();
  stopper.join();
  for (long long k = 1; k < 20; ++k) (void)f.out->Write(ToMsg(2, k, LeaderEstimate{0.0, 0.0}, WallClockNs()));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(rc, kExitStopped);
  EXPECT_EQ(steps_after_stop.load(), 0);
  EXPECT_EQ(d.period(), 1);
}

/// How many resends fit in `ms` [ms] at most when the first is due after `first_ms` and each
/// further one after twice the wait before it, up to 2^kLockstepResendDoublings times the first
/// (bus.h): resend n + 1 is due at sum_{i<=n} first_ms 2^min(i, doublings). A waiting period's
/// first wait is kLockstepResendS here (no typical period yet).
long long ResendsWithin(double ms, double first_ms = kLockstepResendS * 1e3) {
  long long n = 0;
  for (double due = 0.0;; ++n) {
    due += first_ms * static_cast<double>(1LL << std::min<long long>(n, kLockstepResendDoublings));
    if (due > ms) return n;
  }
}

// Where datagrams may be lost, a period that waits writes the agent's last samples again, the
// waits doubling (the writer of a lost sample waits too, so it repairs it); never more often.
// On loopback (reliable) nothing is resent.
TEST(LockstepDriver, AWaitingPeriodWritesTheAgentsLastSamplesAgainWhereDatagramsMayBeLost) {
  for (const bool lossy : {true, false}) {
    Fixture f(10.0, lossy);
    ASSERT_TRUE(f.AllMatched());
    LockstepDriver* driver = nullptr;
    const auto made = Clock::now();
    LockstepDriver d(
        f.rt,
        [&] {
          ftc_msgs::Estimate e;
          return TakeNext(f, *driver, &e);
        },
        InputReady(f), [](long long) { return std::string(kTopic); });
    driver = &d;
    ASSERT_TRUE(f.own->Write(ToMsg(1, 0, LeaderEstimate{1.0, 2.0}, WallClockNs())));  // before the run, as nodes do
    std::thread stopper([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      f.Stop();
    });
    const int rc = d.Run();  // period 0 never gets its input
    // The period began when the driver was made (its first wait counts from there).
    const double waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - made).count();
    stopper.join();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_EQ(rc, kExitStopped);
    if (lossy) {
      // 300 ms: 14 resends by the schedule (7 by 63.5 ms, then one per 32 ms). At least 10 (the
      // 10th is due at 159.5 ms, so a watcher woken late still sends it), never more than the
      // schedule allows, and the peer got each (loss 1e-12) besides the first write. A fixed
      // 0.5 ms wait would have resent about 600 times.
      EXPECT_GE(d.resends(), 10) << waited_ms;
      EXPECT_LE(d.resends(), ResendsWithin(waited_ms)) << waited_ms;
      EXPECT_GE(f.OwnReceived(), 11u);
      auto lock = f.peer.Lock();
      for (std::size_t i = 0; i < f.own_in->size(); ++i) EXPECT_EQ((*f.own_in)[i].sample.step(), 0);
    } else {
      EXPECT_EQ(d.resends(), 0);
      EXPECT_EQ(f.OwnReceived(), 1u);
    }
  }
}

// The wait before a resend follows the typical period: after periods of 2 ms (inputs written
// 2 ms apart), a stall first resends after 5 ms (4 x 2 ms, capped at kLockstepResendMaxS), not
// after 0.5 ms, and each further resend of the stalled period waits twice as long, so a slow
// machine is not loaded further by resends that repair nothing.
TEST(LockstepDriver, TheWaitBeforeAResendFollowsTheTypicalPeriod) {
  Fixture f(10.0, true);
  ASSERT_TRUE(f.AllMatched());
  LockstepDriver* driver = nullptr;
  std::atomic<long long> last{-1};
  std::atomic<long long> resends_at_stall{-1};
  LockstepDriver d(
      f.rt,
      [&] {
        ftc_msgs::Estimate e;
        if (!TakeNext(f, *driver, &e)) return false;
        last = e.step();
        return true;
      },
      InputReady(f), [](long long) { return std::string(kTopic); });
  driver = &d;
  (void)f.own->Write(ToMsg(1, 0, LeaderEstimate{1.0, 2.0}, WallClockNs()));
  constexpr long long kPeriods = 40;
  std::thread writer([&] {
    // Period k's input is written 2 ms after period k - 1 was stepped, so that every period
    // takes at least 2 ms: inputs written on a fixed clock may arrive two at once on a loaded
    // machine and make a period of microseconds, and the typical period is the shortest one.
    const auto stepped = [&](long long k) {
      for (int i = 0; i < 10000 && last.load() < k; ++i) std::this_thread::sleep_for(std::chrono::microseconds(200));
    };
    for (long long k = 0; k < kPeriods; ++k) {
      stepped(k - 1);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      (void)f.out->Write(ToMsg(2, k, LeaderEstimate{0.0, 0.0}, WallClockNs()));
    }
    stepped(kPeriods - 1);
    resends_at_stall = d.resends();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the stall: period 40 never comes
    f.Stop();
  });
  const int rc = d.Run();
  writer.join();
  EXPECT_EQ(rc, kExitStopped);
  ASSERT_EQ(last.load(), kPeriods - 1);
  // Periods of at least 2 ms: 4 x 2 ms, at most kLockstepResendMaxS.
  EXPECT_EQ(d.resend_after(), std::chrono::milliseconds(5));
  // In the 300 ms stall the waits double from 5 ms (LockstepResendWait): 5, 10, 20, 40, 80 and
  // 160 ms, so 5 resends by 155 ms, a 6th at 315 ms, then one every 320 ms. Bounds 3 and 9: the
  // stall count may start after the first resend, and a slow machine stalls longer than 300 ms
  // (9 is a stall of 1.9 s). A fixed 5 ms wait resent about 60 times, a fixed 0.5 ms one 600.
  const long long in_stall = d.resends() - resends_at_stall.load();
  EXPECT_GE(in_stall, 3);
  EXPECT_LE(in_stall, 9);
}

// An agent that is done still resends while it lingers for STOP (a neighbour may lack its last
// sample): at once, then after 2 kLockstepResendS, the waits doubling as a period's do.
TEST(LockstepDriver, ADoneAgentResendsWhileItLingers) {
  Fixture f(10.0, true);
  ASSERT_TRUE(f.AllMatched());
  LockstepDriver* driver = nullptr;
  std::atomic<long long> resends_at_done{-1};
  std::atomic<Clock::rep> done_at{0};
  LockstepDriver d(
      f.rt,
      [&] {
        ftc_msgs::Estimate e;
        if (!TakeNext(f, *driver, &e)) return false;
        (void)f.own->Write(ToMsg(1, 1, LeaderEstimate{1.0, 2.0}, WallClockNs()));
        resends_at_done = driver->resends();  // a resend while period 0 waited is not the linger's
        done_at = Clock::now().time_since_epoch().count();
        return driver->Done(0);
      },
      InputReady(f), [](long long) { return std::string(kTopic); });
  driver = &d;
  (void)f.out->Write(ToMsg(2, 0, LeaderEstimate{0.0, 0.0}, WallClockNs()));
  std::atomic<long long> resends_at_stop{-1};
  std::atomic<double> lingered_ms{0.0};
  std::thread stopper([&] {
    // The copies arrive while the agent waits for STOP; then it lingers 300 ms more.
    for (int i = 0; i < 500 && f.OwnReceived() < 10; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    lingered_ms =
        std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch() - Clock::duration(done_at.load()))
            .count();
    resends_at_stop = d.resends();
    f.Stop();
  });
  const int rc = d.Run();
  stopper.join();
  EXPECT_EQ(rc, kExitDone);
  EXPECT_GE(f.OwnReceived(), 10u);
  // The linger resends at once (the 1 + below), then after 1, 2, 4, ... 64 ms: 9 by 191 ms,
  // when the peer has its 10 copies, and 13 by 447 ms. Never more than that schedule allows in
  // the time lingered; a fixed 1 ms would have sent about 500.
  const long long lingering = resends_at_stop.load() - resends_at_done.load();
  EXPECT_GE(lingering, 9);
  EXPECT_LE(lingering, 1 + ResendsWithin(lingered_ms.load(), 2 * kLockstepResendS * 1e3)) << lingered_ms.load();
}

}  // namespace
}  // namespace ftc::bus
