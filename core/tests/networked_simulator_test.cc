// ftc simulate --network: the real-time schedule over a modelled network, in one process.
#include "ftc/networked_simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "ftc/realtime_step.h"
#include "ftc/simulator.h"

namespace ftc {
namespace {

/// Every record's numbers, to compare two runs bit for bit.
class Capture : public StepSink {
 public:
  void OnStep(const StepRecord& r) override {
    values.insert(values.end(), {r.t, r.x0, r.v0, r.u0});
    for (int i = 0; i < r.n; ++i) values.insert(values.end(), {r.x[i], r.v[i], r.xhat[i], r.vhat[i], r.u[i]});
    last_tracking = ComputeErrors(r).tracking;
  }
  std::vector<double> values;
  double last_tracking = 0.0;
};

Scenario AtRate(double hz, double duration) {
  Scenario s = PaperExample();
  s.simulation.period = 1.0 / hz;
  s.simulation.scheme = Scheme::kImplicit;  // as ftc run --mode realtime
  s.simulation.duration = duration;
  return s;
}

TEST(NetworkedSimulator, IdealNetworkIsTheSampledDataSimulation) {
  const Scenario s = AtRate(1000, 1.5);
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  Capture a;
  Capture b;
  ASSERT_TRUE(Simulate(s, d, g, a).completed);
  const NetworkedResult r = SimulateNetworked(s, d, g, LinkModel{}, {}, b);
  ASSERT_TRUE(r.run.completed);
  EXPECT_EQ(a.values, b.values);  // bit for bit: every sample on time
  EXPECT_EQ(r.tally.lost, 0);
  EXPECT_EQ(r.tally.late, 0);
  EXPECT_EQ(r.tally.missing, 0);
}

/// Every axis's records of every period, to compare an R^d run with scalar ones.
class AxesCapture : public AxesSink {
 public:
  void OnStep(const std::vector<StepRecord>& axes) override {
    if (per_axis.size() < axes.size()) per_axis.resize(axes.size());
    for (std::size_t a = 0; a < axes.size(); ++a) per_axis[a].OnStep(axes[a]);
  }
  std::vector<Capture> per_axis;
};

// In R^d over a network: with an ideal network it is the sampled-data simulation of every axis
// (SimulateAxes, which runs no link model), bit for bit; over a lossy one each axis sees the
// losses a scalar run of that axis sees (a lost sample carries every axis), so axis a equals
// SimulateNetworked of AxisScenario(s, a), and the tally is one run's.
TEST(NetworkedSimulator, EveryAxisOverTheOneNetwork) {
  Scenario s = AtRate(200, 1.0);
  AxisSpec second;
  second.leader = s.leader;
  second.leader.x0 = 3.0;
  second.followers = s.followers;
  for (auto& f : second.followers) f.x0 = -f.x0;
  s.extra_axes.push_back(second);
  ASSERT_TRUE(ValidateScenario(s).empty());
  const GraphModel g = BuildGraphModel(s.graph);
  const std::vector<Design> designs = ComputeAxisDesigns(s, g);
  AxesCapture ideal;
  AxesCapture sampled;
  ASSERT_TRUE(SimulateNetworkedAxes(s, designs, g, LinkModel{}, {}, ideal).run.completed);
  ASSERT_TRUE(SimulateAxes(s, designs, g, sampled).completed);
  ASSERT_EQ(ideal.per_axis.size(), 2u);
  for (std::size_t a = 0; a < 2; ++a) EXPECT_EQ(ideal.per_axis[a].values, sampled.per_axis[a].values) << a;
  AxesCapture lossy;
  const NetworkedResult r = SimulateNetworkedAxes(s, designs, g, LinkModel{0.1, 7}, {}, lossy);
  ASSERT_TRUE(r.run.completed);
  EXPECT_GT(r.tally.lost, 0);
  for (int a = 0; a < 2; ++a) {
    Capture scalar;
    const NetworkedResult ra =
        SimulateNetworked(AxisScenario(s, a), designs[static_cast<std::size_t>(a)], g, LinkModel{0.1, 7}, {}, scalar);
    EXPECT_EQ(lossy.per_axis[static_cast<std::size_t>(a)].values, scalar.values) << a;
    EXPECT_EQ(ra.tally.lost, r.tally.lost) << a;  // the same draws on every axis
  }
  EXPECT_NE(lossy.per_axis[0].values, ideal.per_axis[0].values);  // the losses mattered
}

TEST(NetworkedSimulator, LossIsCountedAndSeeded) {
  const Scenario s = AtRate(1000, 0.5);
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  Capture a;
  Capture b;
  Capture c;
  const NetworkedResult ra = SimulateNetworked(s, d, g, LinkModel{0.1, 7}, {}, a);
  const NetworkedResult rb = SimulateNetworked(s, d, g, LinkModel{0.1, 7}, {}, b);
  const NetworkedResult rc = SimulateNetworked(s, d, g, LinkModel{0.1, 8}, {}, c);
  ASSERT_TRUE(ra.run.completed);
  EXPECT_EQ(a.values, b.values);  // same seed, same run
  EXPECT_NE(a.values, c.values);
  // Periods 0..500. Every period: the plant's N + 1 = 6 states and the leader's state to its
  // 2 linked followers; every period but the last: u0, the 5 followers' controls and their
  // estimates to each neighbour (2 |E| = 8); and the 8 estimates of period 0, sent before it.
  EXPECT_EQ(ra.tally.sent, (6 + 2) * 501 + (1 + 5 + 8) * 500 + 8);
  const double p = static_cast<double>(ra.tally.lost) / static_cast<double>(ra.tally.sent);
  EXPECT_NEAR(p, 0.1, 0.02);  // 5 binomial sigmas of 11000 draws: 0.014
  EXPECT_GT(ra.tally.late, 0);
  // Is anyone cut off? With every sample lost, every follower in every period; with none lost,
  // nobody.
  Capture none;
  Capture all;
  EXPECT_EQ(SimulateNetworked(s, d, g, LinkModel{0.0, 7}, {}, none).tally.cut_off, 0);
  EXPECT_EQ(SimulateNetworked(s, d, g, LinkModel{1.0, 7}, {}, all).tally.cut_off, 5 * 501);
}

TEST(NetworkedSimulator, ADelayOfAPeriodMakesInputsLateNotMissing) {
  const Scenario s = AtRate(1000, 0.3);
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  Capture a;
  const NetworkedResult r = SimulateNetworked(s, d, g, LinkModel{0.0, 1, 0.0015, 0.0}, {}, a);
  ASSERT_TRUE(r.run.completed);
  EXPECT_EQ(r.tally.lost, 0);
  EXPECT_GT(r.tally.late, r.tally.sent / 2);  // 1.5 periods: nearly every input is a period late
  // Missing only in the first two periods, before anything arrived (12 inputs a period).
  EXPECT_LT(r.tally.missing, 30);
  // The same delay beyond --stale-after (2 ms with 1 ms): every input is missing.
  Capture b;
  const NetworkedResult r2 = SimulateNetworked(s, d, g, LinkModel{0.0, 1, 0.0015, 0.0}, {0.001, 0}, b);
  EXPECT_GT(r2.tally.missing, r2.tally.sent / 2);
}

// A best-effort DDS reader drops a writer's sample that arrives after a later one (DDS 1.4,
// 2.2.3.14), and so does the model. Every link sends one sample per period h, each delayed
// d + U, U uniform on [-J, J]. With J = h, sample n is dropped when the next one arrives first,
// U_n - U_{n+1} > h (a sample two periods on would need a difference over 2h = 2J): the
// difference of two uniforms on [-h, h] is triangular on [-2h, 2h], and its tail beyond h holds
// (1/2)(1/2)^2 = 1/8 of it. With J = h/2 the difference never exceeds h: none is dropped
// (but of samples sent together).
TEST(NetworkedSimulator, ASampleOvertakenByALaterOneIsDroppedAsDdsDoes) {
  const Scenario s = AtRate(100, 5.0);
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  Capture a;
  // A lead of 3 periods, as --control-lead auto gives for 30 ms at 100 Hz: without one the
  // controls come 2-3 periods late and the run diverges.
  const RealtimeOptions lead3{0.05, 3};
  const NetworkedResult r = SimulateNetworked(s, d, g, LinkModel{0.0, 1, 0.02, 0.01}, lead3, a);
  ASSERT_TRUE(r.run.completed);
  const double p = static_cast<double>(r.tally.overtaken) / static_cast<double>(r.tally.sent);
  // About 11 000 samples in pairs that are not independent (sample n's draw decides pairs n - 1
  // and n): 0.015 is over 4 binomial sigmas (0.003) at twice the variance.
  EXPECT_NEAR(p, 0.125, 0.015) << r.tally.overtaken << " of " << r.tally.sent;
  // At J = h/2 only the leader's first controls can be: u0 of periods 0..3 all go out at period
  // 0 (LeaderInputPeriods), so at most 3 of them arrive after a later one.
  Capture b;
  EXPECT_LE(SimulateNetworked(s, d, g, LinkModel{0.0, 1, 0.02, 0.005}, lead3, b).tally.overtaken, 3);
}

/// Steady max |v_i - v0| over the last sixth of a run (as summary.json's steady state).
class Steady : public StepSink {
 public:
  explicit Steady(double from) : from_(from) {}
  void OnStep(const StepRecord& r) override {
    if (r.t >= from_) velocity = std::max(velocity, ComputeErrors(r).velocity);
  }
  double velocity = 0.0;

 private:
  double from_;
};

// --control-lead: with a one-way delay of 1 ms +- 0.5 ms at 1 kHz, a control computed at the end
// of period k reaches the plant after it integrated [t_k, t_{k+1}]; computed two periods ahead
// it arrives in time. Lead 2 at least halves the steady velocity error here (seed 1: 0.024 ->
// 0.0055), and on an ideal network lead 0 is the sampled-data simulation (test above).
TEST(NetworkedSimulator, AControlLeadOfTwoPeriodsHalvesTheErrorOfAOnePeriodDelay) {
  const Scenario s = AtRate(1000, 3.0);
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const LinkModel net{0.0, 1, 0.001, 0.0005};
  Steady lead0(2.5);
  Steady lead2(2.5);
  ASSERT_TRUE(SimulateNetworked(s, d, g, net, {0.05, 0}, lead0).run.completed);
  ASSERT_TRUE(SimulateNetworked(s, d, g, net, {0.05, 2}, lead2).run.completed);
  EXPECT_LT(lead2.velocity, 0.5 * lead0.velocity) << lead2.velocity << " vs " << lead0.velocity;
}

/// --control-lead auto (realtime_step.h): the schedule gives a control of period k + D computed
/// at period k (D + 1 + kPlantWindow - kFollowerWindow) h = (D + 0.35) h to reach the plant, so
/// the lead is the smallest D for which that exceeds the largest delay, capped at 6. The cases
/// are computed by hand from that rule, the edges on both sides.
TEST(AutoControlLead, IsTheSmallestLeadWhoseTimeExceedsTheLargestDelay) {
  EXPECT_DOUBLE_EQ(realtime::kLeadMargin, 0.35);
  EXPECT_EQ(realtime::AutoControlLead(0.0, 1e-3), 0);
  EXPECT_EQ(realtime::AutoControlLead(0.3e-3, 1e-3), 0);   // below 0.35 h
  EXPECT_EQ(realtime::AutoControlLead(0.36e-3, 1e-3), 1);  // just above
  EXPECT_EQ(realtime::AutoControlLead(1.5e-3, 1e-3), 2);   // 1 ms +- 0.5 ms at 1 kHz
  EXPECT_EQ(realtime::AutoControlLead(30e-3, 1e-2), 3);    // 20 ms +- 10 ms at 100 Hz
  EXPECT_EQ(realtime::AutoControlLead(6.3e-3, 1e-3), 6);
  EXPECT_EQ(realtime::AutoControlLead(1.0, 1e-3), 6);  // beyond any lead: the largest
}

/// The leader's u0 schedule under a control lead D (realtime_step.h): at period 0 it sends
/// u0(0..D), after that u0(k + D) alone, and nothing past the last period.
TEST(LeaderInputPeriods, SendsEachPeriodOnceDPeriodsAhead) {
  const long long steps = 10;
  for (int lead : {0, 2, 5}) {
    std::vector<int> sent(static_cast<std::size_t>(steps), 0);
    for (long long k = 0; k < steps; ++k) {
      const auto r = realtime::LeaderInputPeriods(k, lead, steps);
      for (long long m = r.first; m <= r.last; ++m) ++sent[static_cast<std::size_t>(m)];
      if (r.first <= r.last) {
        EXPECT_EQ(r.last, std::min(k + lead, steps - 1));
      }
    }
    for (long long m = 0; m < steps; ++m)
      EXPECT_EQ(sent[static_cast<std::size_t>(m)], 1) << "lead " << lead << " m " << m;
  }
  EXPECT_EQ(realtime::LeaderInputPeriods(0, 2, steps).last, 2);
  EXPECT_EQ(realtime::LeaderInputPeriods(4, 2, steps).first, 6);
}

TEST(ObservedAcceleration, IsTheVelocityChangeOverTheSamplesPeriods) {
  EXPECT_DOUBLE_EQ(realtime::ObservedAcceleration(3.0, 7, 1.0, 5, 0.01), 100.0);  // 2 m/s over 2 periods of 10 ms
}

TEST(RealtimeFollowerStep, SaysWhetherTheLeaderReachedTheObserver) {
  // Follower 1 of the paper's graph: b_1 = 1 and neighbours 3, 4, 5. It hears the leader
  // through a usable leader sample or a usable estimate of a neighbour with a_ij > 0, and is
  // cut off with neither: a zero weight (an edge absent from the graph in force) does not count.
  const Scenario s = PaperExample();
  const GraphModel g = BuildGraphModel(s.graph);
  FollowerConfig c = MakeFollowerConfig(s, ComputeDesign(s, g), g, 1);
  ASSERT_EQ(c.neighbours.size(), 3U);
  const realtime::HeldInput plant{true, 0, {0.0, 0.0}, 0.0};
  const realtime::HeldInput usable{true, 0, {1.0, 0.0}, 0.0};
  std::vector<realtime::HeldInput> est(3);  // none usable
  std::vector<NeighbourEstimate> scratch;
  const double u[1] = {0.0};
  const auto heard = [&](const realtime::HeldInput* leader) {
    return realtime::RealtimeFollowerStep(c, {0.0, 0.0}, plant, leader, est.data(), u, 0, 1e-3, 1, 0.0, scratch).heard;
  };
  const realtime::HeldInput missing{};
  EXPECT_TRUE(heard(&usable));
  EXPECT_FALSE(heard(&missing));
  est[1] = usable;
  EXPECT_TRUE(heard(&missing));
  c.neighbours[1].weight = 0.0;
  EXPECT_FALSE(heard(&missing));
  c.b = 0.0;
  est[1] = missing;
  EXPECT_FALSE(heard(&usable));  // a leader sample with b_i = 0 is not read
}

}  // namespace
}  // namespace ftc
