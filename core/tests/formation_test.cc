// Formations (followers[i].offset, docs/formations.md): follower i tracks x0 + d_i.
//
// The independent reference is a change of coordinates. With y_i = x_i - d_i the plant is still
// x_i'' = u_i + Delta_i, so y_i'' = u_i + Delta_i, and the controller's errors (x_i - d_i) - xhat_i
// are the paper's errors of y_i. A formation run from x_i(0) is therefore the offset-free run
// from y_i(0) = x_i(0) - d_i, shifted by d_i: same settling times, same bounds (Theorems 3
// and 4 hold for y), x_i(t) = y_i(t) + d_i. In floating point the two differ by rounding only
// where x_i - d_i is not exact, so the comparison allows the rounding of |x| ~ 10 m
// amplified by the sliding mode's chattering (below).

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ftc/agent.h"
#include "ftc/metrics.h"
#include "ftc/simulator.h"

namespace ftc {
namespace {

class Last : public StepSink {
 public:
  explicit Last(const Scenario& s) : metrics(1e-3, 1e-3, 1e-3, s.simulation.duration * 5 / 6) {
    metrics.Offsets(FormationOffsets(s));
  }
  void OnStep(const StepRecord& r) override {
    metrics.Add(r);
    x0 = r.x0;
    x.assign(r.x, r.x + r.n);
    xhat.assign(r.xhat, r.xhat + r.n);
  }
  RunMetrics metrics;
  double x0 = 0.0;
  std::vector<double> x, xhat;
};

Last RunScenario(const Scenario& s) {
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  Last sink(s);
  const SimulationResult r = Simulate(s, d, g, sink);
  EXPECT_TRUE(r.completed) << r.stop_reason;
  return sink;
}

// Offsets that are exact binary fractions, so that x_i(0) - d_i is exact and the two runs
// start from bit-identical errors.
const double kOffsets[5] = {0.5, -0.5, 1.0, -1.25, 2.0};

Scenario Formation(Scheme scheme) {
  Scenario s = PaperExample();
  s.simulation.scheme = scheme;
  if (scheme == Scheme::kImplicit) s.simulation.period = 1e-3;
  for (int i = 0; i < 5; ++i) s.followers[static_cast<std::size_t>(i)].offset = kOffsets[i];
  return s;
}

Scenario ShiftedToOffsetFree(Scenario s) {
  for (FollowerSpec& f : s.followers) {
    f.x0 -= f.offset;
    f.offset = 0.0;
  }
  return s;
}

void ExpectFormationIsTheShiftedRun(Scheme scheme) {
  const Scenario f = Formation(scheme);
  const Last a = RunScenario(f);
  const Last b = RunScenario(ShiftedToOffsetFree(f));
  const double h = f.Period();
  // Settling times: the errors are the same up to rounding, so they cross the tolerance in the
  // same period or, where rounding decides a crossing, in a neighbouring one.
  for (auto [ma, mb] : {std::pair{&a.metrics.tracking(), &b.metrics.tracking()},
                        std::pair{&a.metrics.observer_position(), &b.metrics.observer_position()}}) {
    ASSERT_TRUE(ma->Time(h).has_value());
    ASSERT_TRUE(mb->Time(h).has_value());
    EXPECT_NEAR(*ma->Time(h), *mb->Time(h), 3 * h);
  }
  for (int i = 0; i < 5; ++i) {
    // The observer never sees d_i: the estimates agree to rounding. The positions agree up to
    // the shift: 1e-9 m is ~1e6 ulps of 10 m, room for the sliding mode's sign() to amplify
    // rounding for ~3e5 periods, and 1e6 times below the 1e-3 tolerance.
    EXPECT_NEAR(a.xhat[static_cast<std::size_t>(i)], b.xhat[static_cast<std::size_t>(i)], 1e-9);
    EXPECT_NEAR(a.x[static_cast<std::size_t>(i)] - kOffsets[i], b.x[static_cast<std::size_t>(i)], 1e-9);
    // And the formation is reached: x_i -> x0 + d_i within the tolerance.
    EXPECT_NEAR(a.x[static_cast<std::size_t>(i)], a.x0 + kOffsets[i], 1e-3) << "follower " << i + 1;
  }
}

TEST(Formation, IsTheOffsetFreeRunShiftedEuler) {
  ExpectFormationIsTheShiftedRun(Scheme::kEuler);
}
TEST(Formation, IsTheOffsetFreeRunShiftedImplicit) {
  ExpectFormationIsTheShiftedRun(Scheme::kImplicit);
}

TEST(Formation, SettlesWithinThePapersBounds) {
  const Scenario s = Formation(Scheme::kEuler);
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const Last a = RunScenario(s);
  const std::optional<double> t = a.metrics.tracking().Time(s.Period());
  ASSERT_TRUE(t.has_value());
  EXPECT_LE(*t, d.bound.tracking);
}

TEST(Formation, TrackingIsJudgedOnTheFormationError) {
  // One record with every follower exactly at x0 + d_i: no position error. Without the
  // offsets the same record has error max |d_i| = 2.
  const double x0 = 3.0;
  std::vector<double> x, v(5, 0.0), xh(5, x0), vh(5, 0.0), u(5, 0.0), d(kOffsets, kOffsets + 5);
  for (double di : d) x.push_back(x0 + di);
  StepRecord r;
  r.x0 = x0;
  r.n = 5;
  r.x = x.data();
  r.v = v.data();
  r.xhat = xh.data();
  r.vhat = vh.data();
  r.u = u.data();
  EXPECT_EQ(ComputeErrors(r, {}, d).position, 0.0);
  EXPECT_EQ(ComputeErrors(r).position, 2.0);
}

}  // namespace
}  // namespace ftc
