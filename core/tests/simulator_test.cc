#include "ftc/simulator.h"

#include "ftc/agent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace ftc {
namespace {

class MetricsSink : public StepSink {
 public:
  explicit MetricsSink(const Scenario& s)
      : metrics(s.simulation.tolerance, s.simulation.tolerance, s.simulation.tolerance, s.simulation.duration * 5 / 6) {
  }
  void OnStep(const StepRecord& r) override {
    metrics.Add(r);
    last_u.assign(r.u, r.u + r.n);
    last_xhat.assign(r.xhat, r.xhat + r.n);
  }
  RunMetrics metrics;
  std::vector<double> last_u;
  std::vector<double> last_xhat;
};

struct SimRun {
  SimulationResult result;
  RunMetrics metrics;
  Design design;
};

/// The settling time of `m`, or a failure and +infinity when its error never settled: every
/// EXPECT_LE/EXPECT_NEAR of an unsettled run against a bound then fails as well.
double SettledAt(const SettlingMeter& m, double h, const char* what) {
  const std::optional<double> t = m.Time(h);
  if (!t) {
    ADD_FAILURE() << what << " never settled";
    return std::numeric_limits<double>::infinity();
  }
  return *t;
}

SimRun Simulated(const Scenario& s) {
  const GraphModel g = BuildGraphModel(s.graph);
  Design d = ComputeDesign(s, g);
  MetricsSink sink(s);
  SimulationResult r = Simulate(s, d, g, sink);
  return {r, sink.metrics, d};
}

// The paper's example against Table 1 (slacks 0.08709 / 0.8744 / 0.743 autonomous,
// 0.0023 / 0.0016 / 0.1154 non-autonomous, i.e. T = bound - slack). The paper does not give
// its tolerance, its step or its graph (Fig. 2 is missing; 240 graphs match lambda_min), so the
// settling times are compared within bands wide enough for those unknowns; the bounds are
// asserted exactly.
TEST(Simulator, PaperExampleAutonomousAgainstTable1) {
  Scenario s = PaperExample();
  s.simulation.tolerance = 1e-3;
  const SimRun run = Simulated(s);
  ASSERT_TRUE(run.result.completed) << run.result.stop_reason;
  const double h = s.Period();
  const double t1 = SettledAt(run.metrics.observer_velocity(), h, "observer_velocity");
  const double t2 = SettledAt(run.metrics.observer_position(), h, "observer_position");
  const double t3 = SettledAt(run.metrics.tracking(), h, "tracking");
  EXPECT_NEAR(t1, 0.1 - 0.08709, 0.01);  // paper T1 = 0.0129 (text: 0.013)
  EXPECT_NEAR(t2, 1.0 - 0.8744, 0.03);   // paper T2 = 0.1256 (text: 0.143)
  EXPECT_NEAR(t3, 2.0 - 0.743, 0.1);     // paper T3 = 1.257 (text: 1.228)
  EXPECT_LE(t1, run.design.bound.observer_velocity);
  EXPECT_LE(t2, run.design.bound.observer_position);
  EXPECT_LE(t3, run.design.bound_paper.tracking);
}

TEST(Simulator, PaperExampleNonAutonomousAgainstTable1) {
  Scenario s = PaperExample();
  s.protocol = Protocol::kNonAutonomous;
  s.simulation.tolerance = 1e-3;
  const SimRun run = Simulated(s);
  ASSERT_TRUE(run.result.completed) << run.result.stop_reason;
  const double h = s.Period();
  const double t1 = SettledAt(run.metrics.observer_velocity(), h, "observer_velocity");
  const double t2 = SettledAt(run.metrics.observer_position(), h, "observer_position");
  const double t3 = SettledAt(run.metrics.tracking(), h, "tracking");
  EXPECT_NEAR(t1, 0.09478, 0.02);  // paper T1 = 0.09478 s
  // Paper T2 = 0.9891 s: its position error settles right at the end of the rho2 window. Ours
  // settles ~0.13 s earlier at tolerance 1e-3 (and at 0.94 s at 1e-4): the gap is the unknown
  // tolerance and graph.
  EXPECT_NEAR(t2, 0.9891, 0.15);
  EXPECT_NEAR(t3, 1.952, 0.1);  // paper T3 = 1.952 s
  EXPECT_LE(t1, run.design.bound.observer_velocity);
  EXPECT_LE(t2, run.design.bound.observer_position);
  // docs/paper-notes.md item 6: the paper's own bound eta_3 T_c3 = 1.8656 s is not met, the corrected 2.252 s is.
  EXPECT_GT(t3, run.design.bound_paper.tracking);
  EXPECT_LE(t3, run.design.bound.tracking);
}

// The fixed-time claim: the bounds hold for widely varied initial conditions. Forward Euler at
// dt = 1e-5 is stable for errors up to ~1e2 with these gains (paper-notes: it needs a smaller step
// while errors are large), so magnitudes span 1e-2..1e2.
TEST(Simulator, AutonomousBoundsHoldForRandomInitialConditions) {
  std::mt19937 rng(2020);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> decade(-2.0, 2.0);
  for (int trial = 0; trial < 10; ++trial) {
    Scenario s = PaperExample();
    s.simulation.duration = 2.6;
    s.simulation.tolerance = 1e-2;
    const double scale = std::pow(10.0, decade(rng));
    for (auto& f : s.followers) {
      f.x0 = scale * unit(rng);
      f.v0 = scale * unit(rng);
      f.xhat0 = scale * unit(rng);
      f.vhat0 = scale * unit(rng);
    }
    const SimRun run = Simulated(s);
    ASSERT_TRUE(run.result.completed) << "trial " << trial << " scale " << scale << ": " << run.result.stop_reason;
    const double h = s.Period();
    const auto t1 = run.metrics.observer_velocity().Time(h);
    const auto t2 = run.metrics.observer_position().Time(h);
    const auto t3 = run.metrics.tracking().Time(h);
    ASSERT_TRUE(t1 && t2 && t3) << "trial " << trial;
    EXPECT_LE(*t1, run.design.bound.observer_velocity) << "trial " << trial << " scale " << scale;
    EXPECT_LE(*t2, run.design.bound.observer_position) << "trial " << trial << " scale " << scale;
    EXPECT_LE(*t3, run.design.bound.tracking) << "trial " << trial << " scale " << scale;
  }
}

TEST(Simulator, Deterministic) {
  Scenario s = PaperExample();
  s.simulation.duration = 0.05;
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  MetricsSink a(s);
  MetricsSink b(s);
  Simulate(s, d, g, a);
  Simulate(s, d, g, b);
  EXPECT_EQ(a.last_u, b.last_u);
  EXPECT_EQ(a.last_xhat, b.last_xhat);
}

TEST(Simulator, EulerDivergenceIsReportedWithAgentAndTime) {
  Scenario s = PaperExample();
  s.simulation.dt = 1e-3;  // forward Euler diverges here (docs/sampled-data.md)
  s.simulation.duration = 1.0;
  const SimRun run = Simulated(s);
  EXPECT_FALSE(run.result.completed);
  EXPECT_NE(run.result.stop_reason.find("diverged at t = "), std::string::npos) << run.result.stop_reason;
  EXPECT_NE(run.result.stop_reason.find("follower "), std::string::npos) << run.result.stop_reason;
  EXPECT_LT(run.result.periods, s.Steps() + 1);
}

TEST(Simulator, ShouldStopEndsTheRunEarly) {
  Scenario s = PaperExample();
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  MetricsSink sink(s);
  int calls = 0;
  const SimulationResult r = Simulate(s, d, g, sink, [&] { return ++calls > 3; });
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.stop_reason.find("stopped"), std::string::npos);
  EXPECT_EQ(r.periods, 3 * 1024 + 1);
}

}  // namespace
}  // namespace ftc

namespace ftc {
namespace {

Scenario Implicit(double h) {
  Scenario s = PaperExample();
  s.simulation.scheme = Scheme::kImplicit;
  s.simulation.dt = h / 10;  // plant sub-stepped 10x under zero-order hold
  s.simulation.period = h;
  return s;
}

RunMetrics MetricsAt(const Scenario& s, double tol_pos, double tol_track, SimulationResult* result) {
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  class Sink : public StepSink {
   public:
    Sink(double tp, double tt, double from) : m(1e9, tp, tt, from) {}
    void OnStep(const StepRecord& r) override { m.Add(r); }
    RunMetrics m;
  } sink(tol_pos, tol_track, 2.5);
  *result = Simulate(s, d, g, sink);
  return sink.m;
}

// docs/sampled-data.md targets at 1 kHz (B* + C-ff), paper's initial conditions.
TEST(ImplicitScheme, MeetsTheOneKilohertzTargets) {
  const Scenario s = Implicit(1e-3);
  SimulationResult r;
  const RunMetrics m = MetricsAt(s, 1e-3, 1e-2, &r);
  ASSERT_TRUE(r.completed) << r.stop_reason;
  EXPECT_LE(SettledAt(m.observer_position(), 1e-3, "observer_position"), 0.15);
  EXPECT_LE(SettledAt(m.tracking(), 1e-3, "tracking"), 1.40);
  EXPECT_LE(m.steady().position, 1e-3);
  EXPECT_LE(m.steady().velocity, 2.5e-3);
  EXPECT_LE(m.steady().position_estimate, 3e-4);
  // The velocity-estimate floor is the one-period information lag, ~7 h |u0| (docs/sampled-data.md, "Where the
  // steady-state floors come from").
  EXPECT_NEAR(m.steady().velocity_estimate, 0.027, 0.003);
}

TEST(ImplicitScheme, NonAutonomousTrackingAtOneKilohertz) {
  Scenario s = Implicit(1e-3);
  s.protocol = Protocol::kNonAutonomous;
  SimulationResult r;
  const RunMetrics m = MetricsAt(s, 1e-3, 1e-2, &r);
  ASSERT_TRUE(r.completed) << r.stop_reason;
  EXPECT_LE(SettledAt(m.tracking(), 1e-3, "tracking"), 2.15);
}

TEST(ImplicitScheme, StableAtOneHundredHertz) {
  const Scenario s = Implicit(1e-2);
  SimulationResult r;
  const RunMetrics m = MetricsAt(s, 1e-1, 1e-1, &r);
  ASSERT_TRUE(r.completed) << r.stop_reason;
  EXPECT_LE(m.steady().position, 0.05);
  EXPECT_LE(m.steady().velocity, 0.15);
}

TEST(ImplicitScheme, NoDivergenceForRandomStartsAtOneKilohertzAndOneHundredHertz) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double h : {1e-3, 1e-2}) {
    for (int trial = 0; trial < 50; ++trial) {
      Scenario s = Implicit(h);
      s.simulation.dt = h;
      s.protocol = trial % 2 ? Protocol::kAutonomous : Protocol::kNonAutonomous;
      for (auto& f : s.followers) {
        f.x0 = 1e2 * unit(rng);
        f.v0 = 1e2 * unit(rng);
        f.xhat0 = 1e2 * unit(rng);
        f.vhat0 = 1e2 * unit(rng);
      }
      SimulationResult r;
      const RunMetrics m = MetricsAt(s, 0.1, 0.2, &r);
      ASSERT_TRUE(r.completed) << "h = " << h << " trial " << trial << ": " << r.stop_reason;
      // Converged by the end (loose: the 100 Hz floors are 0.034 / 0.103, docs/sampled-data.md).
      EXPECT_TRUE(m.tracking().Time(h).has_value()) << "h = " << h << " trial " << trial;
    }
  }
}

TEST(ImplicitScheme, EulerAtLoopRatesReportsTheDivergence) {
  for (double h : {1e-3, 1e-2}) {
    Scenario s = PaperExample();
    s.simulation.dt = h;
    SimulationResult r;
    MetricsAt(s, 1e-3, 1e-2, &r);
    EXPECT_FALSE(r.completed);
    EXPECT_NE(r.stop_reason.find("diverged at t = "), std::string::npos);
  }
}

}  // namespace
}  // namespace ftc

namespace ftc {
namespace {

// A late sample carried along the double integrator equals what PlantAdvance integrates with
// the same held acceleration and no disturbance (an independent path: sub-stepped Euler is
// exact for constant acceleration up to its O(dt) term, so compare with a fine step). tau = 0
// returns the sample itself, bit for bit.
TEST(PredictHeld, MatchesTheDoubleIntegratorUnderAHeldInput) {
  const PlantState s{1.5, -2.0};
  const PlantState same = PredictHeld(s, 3.0, 0.0);
  EXPECT_EQ(same.x, s.x);
  EXPECT_EQ(same.v, s.v);
  const double tau = 2e-3;
  const PlantState p = PredictHeld(s, 3.0, tau);
  const PlantState e = PlantAdvance(s, 3.0, nullptr, 0.0, tau, 100000);
  // 1e5 sub-steps add ~1e5 roundings of ~2e-16 each: 1e-10 bounds that; Euler's own position
  // error for constant acceleration is a dt tau / 2 = 6e-11.
  EXPECT_NEAR(p.v, e.v, 1e-10);
  EXPECT_NEAR(p.x, e.x, 2e-10);
  EXPECT_DOUBLE_EQ(p.x, 1.5 - 4e-3 + 0.5 * tau * tau * 3.0);
}

}  // namespace
}  // namespace ftc

namespace ftc {
namespace {

// The paper's leader, u0 = 4 cos(2t), held over each period h (zero-order hold). Reference: the
// exact solution of the double integrator under that piecewise-constant input, v += h u,
// x += h v + h^2 u / 2 per period (an independent formula). Sub-stepped Euler is exact in v and
// errs by h dt |u| / 2 per period in x: <= T dt max|u0| / 2 = 2e-4 at T = 1 s, dt = 1e-4.
// Advancing in two legs must equal one leg bit for bit (it is the plant's own recursion).
TEST(AdvanceLeader, FollowsTheHeldInputExactlyAndComposes) {
  Scenario s = PaperExample();
  s.simulation.dt = 1e-4;
  s.simulation.period = 1e-3;
  const double h = 1e-3;
  double x = s.leader.x0;
  double v = s.leader.v0;
  for (int m = 0; m < 1000; ++m) {
    const double u = 4.0 * std::cos(2.0 * m * h);
    x += h * v + 0.5 * h * h * u;
    v += h * u;
  }
  const PlantState one = AdvanceLeader(s, {s.leader.x0, s.leader.v0}, 0, 1000);
  EXPECT_NEAR(one.v, v, 1e-9);
  EXPECT_NEAR(one.x, x, 2.5e-4);
  const PlantState two = AdvanceLeader(s, AdvanceLeader(s, {s.leader.x0, s.leader.v0}, 0, 400), 400, 1000);
  EXPECT_EQ(one.x, two.x);
  EXPECT_EQ(one.v, two.v);
  const PlantState none = AdvanceLeader(s, {1.0, 2.0}, 7, 7);
  EXPECT_EQ(none.x, 1.0);
  EXPECT_EQ(none.v, 2.0);
}

}  // namespace
}  // namespace ftc
