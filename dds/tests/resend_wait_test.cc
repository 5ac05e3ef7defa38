// LockstepResendWait (dds/include/ftc/dds/bus.h): how long a lock-step period that waits lets
// pass before each further resend.
#include <gtest/gtest.h>

#include <chrono>

#include "ftc/dds/bus.h"

namespace ftc::bus {
namespace {

using std::chrono::microseconds;

TEST(LockstepResendWait, DoublesWithEachResendOfThePeriodUpToItsCap) {
  const microseconds first(500);
  // No resend yet: the first wait. Then 1, 2, 4, ... ms, doubling kLockstepResendDoublings
  // times (6: 32 ms after 0.5 ms) and no further.
  EXPECT_EQ(LockstepResendWait(first, 0), microseconds(500));
  EXPECT_EQ(LockstepResendWait(first, 1), microseconds(1000));
  EXPECT_EQ(LockstepResendWait(first, 2), microseconds(2000));
  EXPECT_EQ(LockstepResendWait(first, 5), microseconds(16000));
  EXPECT_EQ(LockstepResendWait(first, 6), microseconds(32000));
  EXPECT_EQ(LockstepResendWait(first, 7), microseconds(32000));
  EXPECT_EQ(LockstepResendWait(first, 1000000), microseconds(32000));
  // A count that cannot happen (negative) waits the first wait, not a shifted garbage value.
  EXPECT_EQ(LockstepResendWait(first, -3), microseconds(500));
}

TEST(LockstepResendWait, BoundsTheResendsOfAPeriodThatNeverMoves) {
  // A peer that never answers: over one second of waiting, a period resends at most
  // kLockstepResendDoublings + 1000 / 32 times (doubling, then every 32 ms), where a fixed
  // 0.5 ms wait resent 2000 times and, on a secure multi-host run, fed on itself
  // (docs/dds.md, "Loss": 34 periods/s against 339 with the doubling).
  const microseconds first(500);
  microseconds waited(0);
  int resends = 0;
  while (waited + LockstepResendWait(first, resends) <= std::chrono::seconds(1)) {
    waited += LockstepResendWait(first, resends);
    ++resends;
  }
  EXPECT_LE(resends, kLockstepResendDoublings + 1 + 1000 / 32);
  EXPECT_GE(resends, 30);  // still repairing: a resend at least every 32 ms
}

}  // namespace
}  // namespace ftc::bus
