// Agents in R^d (dimension: d, docs/dimensions.md). The independent reference of each axis is
// the scalar simulator on that axis's scenario: the laws act componentwise, so a run in R^d is
// d runs of the paper's problem, and each axis must equal its own scalar run bit for bit.

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "ftc/simulator.h"

namespace ftc {
namespace {

/// Every record of a run: x, v, xhat, vhat, u of every follower and the leader's x, v, u.
struct Trace : public StepSink {
  void OnStep(const StepRecord& r) override { Put(r); }
  void Put(const StepRecord& r) {
    values.insert(values.end(), {r.t, r.x0, r.v0, r.u0});
    for (const double* g : {r.x, r.v, r.xhat, r.vhat, r.u}) values.insert(values.end(), g, g + r.n);
  }
  std::vector<double> values;
};

struct AxesTrace : public AxesSink {
  explicit AxesTrace(int d) : axes(static_cast<std::size_t>(d)) {}
  void OnStep(const std::vector<StepRecord>& r) override {
    ASSERT_EQ(r.size(), axes.size());
    for (std::size_t a = 0; a < r.size(); ++a) {
      EXPECT_EQ(r[a].k, r[0].k);  // every axis delivers the same period
      axes[a].Put(r[a]);
    }
  }
  std::vector<Trace> axes;
};

/// The paper's example in space: axis 2 and 3 get their own leader input, bound, starts,
/// disturbances and offsets, so that no two axes share a number by accident.
Scenario InSpace(Scheme scheme) {
  Scenario s = PaperExample();
  s.simulation.scheme = scheme;
  s.simulation.duration = 0.3;
  if (scheme == Scheme::kImplicit) {
    s.simulation.dt = 1e-4;
    s.simulation.period = 1e-3;
    s.simulation.duration = 2.0;
  }
  for (int a = 1; a < 3; ++a) {
    AxisSpec axis{s.leader, s.followers};
    axis.leader.x0 = 2.0 * a;
    axis.leader.v0 = -0.5 * a;
    axis.leader.input = Signal::Sine(1.0 + a, 3.0, 0.2 * a);
    axis.leader.u_max = 1.0 + a;
    for (std::size_t i = 0; i < axis.followers.size(); ++i) {
      FollowerSpec& f = axis.followers[i];
      f.x0 = 3.0 * a - static_cast<double>(i);
      f.v0 = 0.1 * static_cast<double>(i * a);
      f.xhat0 = -f.x0;
      f.offset = 0.25 * static_cast<double>(a) * static_cast<double>(i);
      f.disturbance = Signal::Cosine(0.5, 20.0 + a, 0.3 * static_cast<double>(i));
      f.delta = 0.5;
    }
    s.extra_axes.push_back(axis);
  }
  return s;
}

void ExpectEveryAxisIsItsScalarRun(Scheme scheme) {
  const Scenario s = InSpace(scheme);
  ASSERT_EQ(s.dimension(), 3);
  ASSERT_TRUE(ValidateScenario(s).empty());
  const GraphModel g = BuildGraphModel(s.graph);
  const std::vector<Design> designs = ComputeAxisDesigns(s, g);
  AxesTrace all(3);
  const SimulationResult r = SimulateAxes(s, designs, g, all);
  ASSERT_TRUE(r.completed) << r.stop_reason;
  for (int a = 0; a < 3; ++a) {
    const Scenario axis = AxisScenario(s, a);
    Trace alone;
    ASSERT_TRUE(Simulate(axis, ComputeDesign(axis, g), g, alone).completed);
    ASSERT_EQ(all.axes[static_cast<std::size_t>(a)].values.size(), alone.values.size());
    EXPECT_TRUE(all.axes[static_cast<std::size_t>(a)].values == alone.values) << "axis " << a + 1;
  }
  // The gains differ by axis (u0max 4, 2, 3), the bounds do not (deadlines and graph only).
  EXPECT_NE(designs[1].observer.zeta_v, designs[0].observer.zeta_v);
  for (const Design& d : designs) {
    EXPECT_EQ(d.bound.observer_velocity, designs[0].bound.observer_velocity);
    EXPECT_EQ(d.bound.observer_position, designs[0].bound.observer_position);
    EXPECT_EQ(d.bound.tracking, designs[0].bound.tracking);
  }
}

TEST(Axes, EveryAxisIsItsOwnScalarRunBitForBitEuler) {
  ExpectEveryAxisIsItsScalarRun(Scheme::kEuler);
}
TEST(Axes, EveryAxisIsItsOwnScalarRunBitForBitImplicit) {
  ExpectEveryAxisIsItsScalarRun(Scheme::kImplicit);
}

TEST(Axes, MergedMetricsAreTheLatestAndLargestOverTheAxes) {
  RunMetrics a(0.1, 0.1, 0.1, 0.0), b(0.1, 0.1, 0.1, 0.0);
  const double zero = 0.0;
  double big = 1.0;
  StepRecord r{0, 0.0, 0.0, 0.0, 0.0, 1, &zero, &zero, &zero, &zero, &zero};
  StepRecord late = r;
  late.xhat = &big;  // axis b's estimate is off at periods 0..4
  for (long long k = 0; k < 10; ++k) {
    r.k = late.k = k;
    a.Add(r);
    b.Add(k < 5 ? late : r);
  }
  EXPECT_EQ(a.observer_position().Time(1.0).value_or(-1.0), 0.0);  // axis a alone: never off
  a.Merge(b);
  ASSERT_TRUE(a.observer_position().Time(1.0).has_value());
  EXPECT_EQ(*a.observer_position().Time(1.0), 5.0);  // settled after period 4, as axis b
  EXPECT_EQ(a.steady().position_estimate, 1.0);
}

TEST(Axes, AnAxisOutOfRangeIsNamed) {
  Scenario s = InSpace(Scheme::kEuler);
  s.extra_axes[1].followers[2].x0 = std::numeric_limits<double>::quiet_NaN();
  s.extra_axes[0].leader.u_max = -1.0;
  const std::vector<std::string> e = ValidateScenario(s);
  std::string all;
  for (const std::string& m : e) all += m + "\n";
  EXPECT_NE(all.find("followers[3].x[3]"), std::string::npos) << all;
  EXPECT_NE(all.find("leader.u_max[2]"), std::string::npos) << all;
}

}  // namespace
}  // namespace ftc
