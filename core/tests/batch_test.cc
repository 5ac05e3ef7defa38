#include "ftc/batch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ftc/simulator.h"

namespace ftc {
namespace {

/// Simulate's reference for one lane: its settling times (RunMetrics, as `ftc simulate`
/// reports them) and its last record.
struct Reference : public StepSink {
  explicit Reference(const Scenario& s)
      : metrics(s.simulation.tolerance, s.simulation.tolerance, s.simulation.tolerance, 0.0) {
    metrics.Offsets(FormationOffsets(s));  // a formation is judged on x_i - d_i - x0
  }
  void OnStep(const StepRecord& r) override {
    metrics.Add(r);
    last.leader_x = r.x0;
    last.leader_v = r.v0;
    last.x.assign(r.x, r.x + r.n);
    last.v.assign(r.v, r.v + r.n);
    last.xhat.assign(r.xhat, r.xhat + r.n);
    last.vhat.assign(r.vhat, r.vhat + r.n);
  }
  RunMetrics metrics;
  LaneStart last;
};

/// Lanes with starts of moderate size (|state| <= 20) and disturbances of random amplitude
/// (<= delta_i) and phase, plus the scenario's own start as lane 0.
std::vector<LaneStart> RandomLanes(const Scenario& s, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> state(-20.0, 20.0), unit(0.0, 1.0);
  std::vector<LaneStart> lanes{ScenarioLane(s)};
  for (int l = 1; l < count; ++l) {
    LaneStart ls = ScenarioLane(s);
    ls.leader_x = state(rng);
    ls.leader_v = state(rng);
    for (std::size_t i = 0; i < ls.x.size(); ++i) {
      ls.x[i] = state(rng);
      ls.v[i] = state(rng);
      ls.xhat[i] = state(rng);
      ls.vhat[i] = state(rng);
      const double r = unit(rng);  // delta_i = 1 in the paper's example
      const double psi = 2.0 * M_PI * unit(rng);
      ls.amplitude[i] = r * std::cos(psi);
      ls.quadrature[i] = r * std::sin(psi);
    }
    lanes.push_back(ls);
  }
  return lanes;
}

void ExpectSameBits(const LaneStart& a, const LaneStart& b, int lane) {
  EXPECT_EQ(a.leader_x, b.leader_x) << "lane " << lane;
  EXPECT_EQ(a.leader_v, b.leader_v) << "lane " << lane;
  ASSERT_EQ(a.x.size(), b.x.size());
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    EXPECT_EQ(a.x[i], b.x[i]) << "lane " << lane << " follower " << i + 1;
    EXPECT_EQ(a.v[i], b.v[i]) << "lane " << lane << " follower " << i + 1;
    EXPECT_EQ(a.xhat[i], b.xhat[i]) << "lane " << lane << " follower " << i + 1;
    EXPECT_EQ(a.vhat[i], b.vhat[i]) << "lane " << lane << " follower " << i + 1;
  }
}

void ExpectSameTime(const std::optional<double>& a, const std::optional<double>& b, const char* what, int lane) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what << " lane " << lane;
  if (a) {
    EXPECT_EQ(*a, *b) << what << " lane " << lane;
  }
}

/// Every lane of a batch equals Simulate on LaneScenario(s, lane), bit for bit: the
/// independent reference is the scalar simulator every other driver is tested against.
void ExpectLanesEqualSimulate(const Scenario& s, int count, int threads) {
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const std::vector<LaneStart> lanes = RandomLanes(s, count, 11);
  BatchOptions o;
  o.threads = threads;
  const std::vector<LaneResult> got = SimulateBatch(s, d, g, lanes, o);
  ASSERT_EQ(got.size(), lanes.size());
  for (int l = 0; l < count; ++l) {
    const Scenario sl = LaneScenario(s, lanes[static_cast<std::size_t>(l)]);
    Reference ref(sl);
    const SimulationResult r = Simulate(sl, d, g, ref);
    ASSERT_TRUE(r.completed) << "lane " << l << ": " << r.stop_reason;
    EXPECT_EQ(got[static_cast<std::size_t>(l)].diverged_period, -1);
    ExpectSameBits(got[static_cast<std::size_t>(l)].end, ref.last, l);
    const double h = sl.Period();
    ExpectSameTime(got[static_cast<std::size_t>(l)].observer_velocity, ref.metrics.observer_velocity().Time(h),
                   "observer velocity", l);
    ExpectSameTime(got[static_cast<std::size_t>(l)].observer_position, ref.metrics.observer_position().Time(h),
                   "observer position", l);
    ExpectSameTime(got[static_cast<std::size_t>(l)].tracking, ref.metrics.tracking().Time(h), "tracking", l);
  }
}

Scenario Short(Protocol protocol, Scheme scheme) {
  Scenario s = PaperExample();
  s.protocol = protocol;
  s.simulation.scheme = scheme;
  s.simulation.duration = 1.6;  // the observer settles (bounds 0.1 s / 1.0 s); tracking may not
  if (scheme == Scheme::kImplicit) s.simulation.period = 1e-4;  // 10 plant sub-steps per period
  return s;
}

TEST(Batch, EulerLanesEqualSimulateBitForBit) {
  ExpectLanesEqualSimulate(Short(Protocol::kAutonomous, Scheme::kEuler), 5, 1);
}

TEST(Batch, NonAutonomousEulerLanesEqualSimulateBitForBit) {
  ExpectLanesEqualSimulate(Short(Protocol::kNonAutonomous, Scheme::kEuler), 5, 1);
}

TEST(Batch, ImplicitLanesEqualSimulateBitForBit) {
  ExpectLanesEqualSimulate(Short(Protocol::kAutonomous, Scheme::kImplicit), 4, 2);
  ExpectLanesEqualSimulate(Short(Protocol::kNonAutonomous, Scheme::kImplicit), 4, 2);
}

TEST(Batch, FormationLanesEqualSimulateBitForBit) {
  // followers[i].offset enters the controller's errors and the tracking meter (agent.cc,
  // metrics.cc); the lanes must subtract it in the same order. Offsets that are not binary
  // fractions, so that x_i - d_i rounds.
  for (Scheme scheme : {Scheme::kEuler, Scheme::kImplicit}) {
    Scenario s = Short(Protocol::kAutonomous, scheme);
    s.simulation.duration = 3.0;  // tracking settles, so its meter is compared too
    for (std::size_t i = 0; i < s.followers.size(); ++i) s.followers[i].offset = 0.3 * static_cast<double>(i) - 0.7;
    ExpectLanesEqualSimulate(s, 3, 2);
  }
}

TEST(Batch, TheFullPaperExampleSettlesAsSimulateSays) {
  // The whole 3 s horizon: tracking settles too (about 1.3 s), so all three meters are compared.
  Scenario s = PaperExample();
  ExpectLanesEqualSimulate(s, 2, 1);
}

TEST(Batch, ResultsDoNotDependOnThreadsOrBlocks) {
  // 150 lanes: two full blocks of 64 and a partial one, on 1 and 3 threads.
  Scenario s = Short(Protocol::kAutonomous, Scheme::kEuler);
  s.simulation.duration = 0.3;
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const std::vector<LaneStart> lanes = RandomLanes(s, 150, 5);
  BatchOptions one, three;
  one.threads = 1;
  three.threads = 3;
  const auto a = SimulateBatch(s, d, g, lanes, one);
  const auto b = SimulateBatch(s, d, g, lanes, three);
  // A lane alone in its batch: blocks pad with copies, which must not leak into it.
  const auto alone = SimulateBatch(s, d, g, {lanes[129]}, one);
  for (std::size_t l = 0; l < lanes.size(); ++l) {
    ExpectSameBits(a[l].end, b[l].end, static_cast<int>(l));
    ExpectSameTime(a[l].observer_velocity, b[l].observer_velocity, "observer velocity", static_cast<int>(l));
  }
  ExpectSameBits(alone[0].end, a[129].end, 129);
}

TEST(Batch, ADivergingLaneIsFlaggedAtSimulatesPeriod) {
  // Forward Euler at dt = 1e-5 diverges from |state| = 1e3 (docs/verify.md); Simulate stops at
  // the first period whose record is beyond the divergence limit, and so must the lane.
  Scenario s = Short(Protocol::kAutonomous, Scheme::kEuler);
  s.simulation.duration = 0.01;
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  std::vector<LaneStart> lanes{ScenarioLane(s), ScenarioLane(s)};
  lanes[1].x[0] = -1e3;
  lanes[1].v[0] = 1e3;
  lanes[1].xhat[0] = 1e3;
  lanes[1].vhat[0] = -1e3;
  const auto got = SimulateBatch(s, d, g, lanes);
  EXPECT_EQ(got[0].diverged_period, -1);
  Reference ref(s);
  const SimulationResult r = Simulate(LaneScenario(s, lanes[1]), d, g, ref);
  ASSERT_FALSE(r.completed);
  EXPECT_EQ(got[1].diverged_period, r.periods) << r.stop_reason;  // records 0..k-1 were delivered
  EXPECT_FALSE(got[1].observer_velocity.has_value());
}

TEST(Batch, QuadratureDisturbanceIsTheShiftedSine) {
  // A sin(th) + Q cos(th) with A = R cos psi, Q = R sin psi is R sin(th + psi), to rounding.
  Signal a = Signal::Sine(0.0, 40.0, 0.1);
  const double r = 0.7, psi = 1.1;
  a.amplitude = r * std::cos(psi);
  a.quadrature = r * std::sin(psi);
  const Signal b = Signal::Sine(r, 40.0, 0.1 + psi);
  // The two angles, 40 t + 0.1 and 40 t + (0.1 + psi), are rounded differently: a few ulp of
  // the angle (about 116 rad at t = 2.9 s, ulp 1.4e-14), times R < 1.
  for (double t : {0.0, 0.013, 0.5, 2.9}) {
    const double angle_ulp = std::nextafter(40.0 * t + 2.0, 1e9) - (40.0 * t + 2.0);
    EXPECT_NEAR(Evaluate(a, t), Evaluate(b, t), 4.0 * angle_ulp);
  }
  EXPECT_NEAR(SupAbs(a), r, 1e-15);
}

}  // namespace
}  // namespace ftc
