// The metrics over the followers that count: all of them, or, after some were lost during a
// run (ftc run --on-agent-loss continue), the others only.
#include "ftc/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ftc {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// Two followers and a leader at rest at 0; follower 2 is off by `off2` in every quantity.
struct Two {
  double x[2], v[2], xh[2], vh[2], u[2];
  bool present[2] = {true, true};
  Two(double off1, double off2) : x{off1, off2}, v{off1, off2}, xh{off1, off2}, vh{off1, off2}, u{0, 0} {}
  StepRecord At(long long k, bool with_mask) {
    return {k, 0.1 * static_cast<double>(k), 0.0, 0.0, 0.0, 2, x, v, xh, vh, u, with_mask ? present : nullptr};
  }
};

TEST(Metrics, EveryFollowerCountsByDefault) {
  Two a(0.001, 0.5);
  const StepErrors e = ComputeErrors(a.At(0, false));
  EXPECT_EQ(e.tracking, 0.5);
  EXPECT_EQ(e.observer_velocity, 0.5);
}

TEST(Metrics, AFollowerNotJudgedDoesNotCount) {
  Two a(0.001, 0.5);
  const StepErrors e = ComputeErrors(a.At(0, false), {true, false});
  EXPECT_EQ(e.tracking, 0.001);
  EXPECT_EQ(e.observer_position, 0.001);
}

TEST(Metrics, AnAbsentFollowerIsNeitherAnErrorNorADivergence) {
  Two a(0.001, kNan);
  a.present[1] = false;
  EXPECT_EQ(ComputeErrors(a.At(0, true)).tracking, 0.001);
  EXPECT_FALSE(FindDivergence(a.At(0, true)).has_value());
  // The same NaN in a follower that is present is a divergence, named.
  a.present[1] = true;
  ASSERT_TRUE(FindDivergence(a.At(0, true)).has_value());
  EXPECT_NE(FindDivergence(a.At(0, true))->find("follower 2 x = nan"), std::string::npos);
}

TEST(Metrics, SettlingJudgesOnlyTheFollowersThatRemained) {
  // Follower 2 never settles (error 0.5); follower 1 settles at period 3 (error 1 before).
  RunMetrics all(0.01, 0.01, 0.01, 0.0);
  RunMetrics judged(0.01, 0.01, 0.01, 0.0);
  judged.JudgeOnly({1}, 2);
  for (long long k = 0; k < 10; ++k) {
    Two a(k < 3 ? 1.0 : 0.0, 0.5);
    all.Add(a.At(k, false));
    judged.Add(a.At(k, false));
  }
  EXPECT_FALSE(all.tracking().Time(0.1).has_value());
  ASSERT_TRUE(judged.tracking().Time(0.1).has_value());
  EXPECT_NEAR(*judged.tracking().Time(0.1), 0.3, 1e-15);  // (k_last + 1) h = 3 * 0.1
  EXPECT_EQ(judged.steady().position, 1.0);               // steady_from 0: includes k < 3
}

}  // namespace
}  // namespace ftc
