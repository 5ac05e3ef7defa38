#include "ftc/verify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "ftc/simulator.h"

namespace ftc {
namespace {

TEST(Verify, SamplesAreAPureFunctionOfSeedAndIndex) {
  const Scenario s = PaperExample();
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  SampleDistribution a;
  a.seed = 7;
  const LaneStart x = DrawSample(s, d, a, 41);
  const LaneStart y = DrawSample(s, d, a, 41);
  EXPECT_EQ(x.x, y.x);
  EXPECT_EQ(x.quadrature, y.quadrature);
  EXPECT_NE(DrawSample(s, d, a, 42).x, x.x);
  SampleDistribution b = a;
  b.seed = 8;
  EXPECT_NE(DrawSample(s, d, b, 41).x, x.x);
}

TEST(Verify, TheDefaultDistributionIsLogUniformWithRandomSigns) {
  // 2000 samples x 22 states: log10 |state| uniform on [-3, 4] (mean 0.5, each decade about
  // 1/7 of the draws), both signs about half; the disturbances stay within delta_i = 1.
  const Scenario s = PaperExample();
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  const SampleDistribution dist;
  double sum_log = 0.0;
  long long negative = 0, count = 0, decade0 = 0;
  for (std::uint64_t j = 0; j < 2000; ++j) {
    const LaneStart l = DrawSample(s, d, dist, j);
    std::vector<double> all{l.leader_x, l.leader_v};
    for (std::size_t i = 0; i < l.x.size(); ++i) {
      all.insert(all.end(), {l.x[i], l.v[i], l.xhat[i], l.vhat[i]});
      EXPECT_LE(std::hypot(l.amplitude[i], l.quadrature[i]), 1.0);
    }
    for (double v : all) {
      ASSERT_GE(std::fabs(v), 1e-3);
      ASSERT_LE(std::fabs(v), 1e4);
      const double e = std::log10(std::fabs(v));
      sum_log += e;
      decade0 += (e >= 0.0 && e < 1.0) ? 1 : 0;
      negative += v < 0.0 ? 1 : 0;
      ++count;
    }
  }
  const double n = static_cast<double>(count);  // 44000: standard errors 0.01 (mean), 0.0017 (shares)
  EXPECT_NEAR(sum_log / n, 0.5, 0.05);
  EXPECT_NEAR(static_cast<double>(decade0) / n, 1.0 / 7.0, 0.01);
  EXPECT_NEAR(static_cast<double>(negative) / n, 0.5, 0.01);
}

TEST(Verify, ADivergingEulerSampleIsRunAgainImplicitly) {
  // Starts of 1e3 and more diverge under forward Euler at dt = 1e-5 (docs/verify.md); the
  // outcome must come from the implicit scheme and equal Simulate of that lane with it.
  Scenario s = PaperExample();
  s.simulation.duration = 0.3;
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  SampleDistribution dist;
  dist.min_magnitude = 2e3;
  dist.max_magnitude = 5e3;
  long long steps = 0;
  const auto out = RunSamples(s, d, g, dist, 10, 3, 2, &steps);
  ASSERT_EQ(out.size(), 3u);
  for (const SampleOutcome& o : out) {
    EXPECT_EQ(o.scheme, Scheme::kImplicit);
    EXPECT_GE(o.euler_diverged, 0);
    EXPECT_EQ(o.result.diverged_period, -1);
    Scenario si = LaneScenario(s, DrawSample(s, d, dist, o.index));
    si.simulation.scheme = Scheme::kImplicit;
    RunMetrics m(1e-3, 1e-3, 1e-3, 0.0);
    struct Sink : StepSink {
      RunMetrics* m;
      void OnStep(const StepRecord& r) override { m->Add(r); }
    } sink;
    sink.m = &m;
    ASSERT_TRUE(Simulate(si, d, g, sink).completed);
    EXPECT_EQ(o.result.observer_velocity, m.observer_velocity().Time(s.Period()));
  }
  EXPECT_GT(steps, 3LL * 5 * s.Steps());  // the implicit reruns are counted
}

TEST(Verify, SummaryRanksUnsettledSamplesAboveEveryBound) {
  std::vector<SampleOutcome> o(10);
  for (int j = 0; j < 10; ++j) {
    o[static_cast<std::size_t>(j)].index = 100 + static_cast<std::uint64_t>(j);
    o[static_cast<std::size_t>(j)].result.tracking = 0.1 * (j + 1);  // 0.1 .. 1.0
  }
  MetricStats st = Summarize(o, Metric::kTracking, 0.95, 3.0);
  ASSERT_TRUE(st.worst.has_value());
  EXPECT_DOUBLE_EQ(*st.worst, 1.0);
  EXPECT_EQ(st.argmax, 109u);
  EXPECT_DOUBLE_EQ(*st.p50, 0.5);  // nearest rank: the 5th of 10
  EXPECT_DOUBLE_EQ(*st.p90, 0.9);
  EXPECT_DOUBLE_EQ(*st.p99, 1.0);
  EXPECT_EQ(st.exceeded, 1);
  o[3].result.tracking.reset();  // sample 103 never settled
  st = Summarize(o, Metric::kTracking, 0.95, 3.0);
  EXPECT_FALSE(st.worst.has_value());
  EXPECT_FALSE(st.p99.has_value());
  EXPECT_EQ(st.argmax, 103u);
  EXPECT_EQ(st.not_settled, 1);
  EXPECT_EQ(st.exceeded, 2);
  // A horizon shorter than the bound cannot tell whether an unsettled sample exceeds it.
  EXPECT_EQ(Summarize(o, Metric::kTracking, 0.95, 0.9).exceeded, 1);
}

}  // namespace
}  // namespace ftc
