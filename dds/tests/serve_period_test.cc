#include "ftc/dds/serve_period.h"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

namespace ftc::bus {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

/// A bus with Bus's two calls: a mutex, and a wait that another thread's delivery (Deliver)
/// ends early when the predicate holds.
class FakeBus {
 public:
  std::unique_lock<std::mutex> Lock() { return std::unique_lock<std::mutex>(mu_); }
  template <typename Pred>
  bool WaitUntil(Clock::time_point deadline, Pred pred) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_until(lock, deadline, pred);
  }
  template <typename F>
  void Deliver(F f) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      f();
    }
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
};

/// A follower of a host: due at `deadline`, out of time at `window_end`, ready once `fresh`.
struct FakeNode {
  FakeNode(Clock::time_point due, Clock::time_point end) : deadline(due), window_end(end) {}
  Clock::time_point deadline;
  Clock::time_point window_end;
  bool fresh = false;  // under FakeBus's mutex
  std::optional<int> code;
  Clock::time_point stepped_at{};
  double late_us = -1.0;
  double wait_us = -1.0;
  Clock::time_point RealtimeDeadline(long long /*k*/) const { return deadline; }
  Clock::time_point RealtimeWindowEnd(long long /*k*/) const { return window_end; }
  bool RealtimeInputsFresh(long long /*k*/) const { return fresh; }
  std::optional<int> RealtimeStep(long long /*k*/, double late, double wait) {
    stepped_at = Clock::now();
    late_us = late;
    wait_us = wait;
    return code;
  }
};

double Ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// Follower 0's inputs never come; follower 1's are there. 1 is stepped at its deadline, not
// after 0's window: a late neighbour of the same host holds back no other. 0 is stepped at its
// window end. Tolerances: the loop wakes within a few ms on a loaded 2-core VM; the gaps
// asserted are 60 ms and more.
TEST(ServePeriod, AFollowerWhoseInputsAreLateHoldsBackNoOther) {
  FakeBus bus;
  const Clock::time_point t0 = Clock::now();
  FakeNode late{t0 + milliseconds(10), t0 + milliseconds(150)};
  FakeNode ready{t0 + milliseconds(20), t0 + milliseconds(150)};
  ready.fresh = true;
  std::vector<FakeNode*> nodes{&late, &ready};
  std::vector<std::pair<std::size_t, int>> ended;
  ServePeriod(nodes, {0, 1}, 0, bus, [&](std::size_t f, int code) { ended.emplace_back(f, code); });
  EXPECT_GE(Ms(ready.stepped_at - t0), 20.0);
  EXPECT_LT(Ms(ready.stepped_at - t0), 90.0);  // not held until the late one's window end
  EXPECT_GE(Ms(late.stepped_at - t0), 150.0);  // stepped without its inputs, once out of time
  EXPECT_GE(late.wait_us, 130e3);              // from its deadline (10 ms) to its window end
  EXPECT_TRUE(ended.empty());                  // neither step returned a code
}

// A follower that is due waits for its inputs, and is stepped as soon as they are delivered:
// its lateness is how late the loop found it due (small), its wait how long its inputs took.
TEST(ServePeriod, ADueFollowerIsSteppedWhenItsInputsArriveWithItsWaitCounted) {
  FakeBus bus;
  const Clock::time_point t0 = Clock::now();
  FakeNode f{t0 + milliseconds(5), t0 + milliseconds(500)};
  f.code = 7;  // its loop ends at this step
  std::vector<FakeNode*> nodes{&f};
  std::thread deliver([&] {
    std::this_thread::sleep_until(t0 + milliseconds(60));
    bus.Deliver([&] { f.fresh = true; });
  });
  std::vector<std::pair<std::size_t, int>> ended;
  ServePeriod(nodes, {0}, 3, bus, [&](std::size_t i, int code) { ended.emplace_back(i, code); });
  deliver.join();
  EXPECT_GE(Ms(f.stepped_at - t0), 60.0);
  EXPECT_LT(Ms(f.stepped_at - t0), 400.0);  // woken by the delivery, not by the window end
  EXPECT_GE(f.wait_us, 50e3);
  EXPECT_LT(f.late_us, 40e3);
  ASSERT_EQ(ended.size(), 1U);
  EXPECT_EQ(ended[0], (std::pair<std::size_t, int>{0, 7}));
}

}  // namespace
}  // namespace ftc::bus
