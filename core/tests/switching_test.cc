// Switching topologies (graph.schedule, graph.h GraphPhase): the switch period, the follower
// plans, the design over the schedule and the simulator's use of the graph in force.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ftc/agent.h"
#include "ftc/design.h"
#include "ftc/simulator.h"

namespace ftc {
namespace {

/// Every follower hears the leader (b_i = 1) and no other follower: M = I, lambda_min = 1.
GraphPhase AllHearTheLeader(double from, int n) {
  GraphPhase p;
  p.from = from;
  p.leader_links.assign(static_cast<std::size_t>(n), 1.0);
  return p;
}

class Trajectory : public StepSink {
 public:
  void OnStep(const StepRecord& r) override {
    for (int i = 0; i < r.n; ++i) rows.push_back({r.x[i], r.v[i], r.xhat[i], r.vhat[i], r.u[i]});
  }
  std::vector<std::vector<double>> rows;  ///< per period and follower
};

Trajectory Simulated(const Scenario& s) {
  const GraphModel g = BuildGraphModel(s.graph);
  Trajectory t;
  EXPECT_TRUE(Simulate(s, ComputeDesign(s, g), g, t).completed);
  return t;
}

TEST(SwitchPeriod, IsTheFirstPeriodAtOrAfterTheTime) {
  EXPECT_EQ(SwitchPeriod(0.05, 1e-5), 5000);       // 0.05 / 1e-5 rounds to 4999.999...: still 5000
  EXPECT_EQ(SwitchPeriod(0.0500001, 1e-5), 5001);  // 5000.01 periods: the next one
  EXPECT_EQ(SwitchPeriod(0.5e-3, 1e-3), 1);
  EXPECT_EQ(SwitchPeriod(2e-3, 1e-3), 2);
}

TEST(FollowerPlan, ThePhaseInForceAndTheUnionOfNeighbours) {
  // Paper graph from 0, then 1-2 only (b_1 = 1) from 10 periods of 1 ms on.
  Scenario s = PaperExample();
  s.simulation.dt = 1e-3;
  GraphPhase p;
  p.from = 0.01;
  p.edges = {{1, 2, 2.0}, {2, 3, 1.0}, {3, 4, 1.0}, {4, 5, 1.0}};
  p.leader_links = {1.0, 0.0, 0.0, 0.0, 0.0};
  s.graph.schedule = {p};
  const FollowerPlan plan = MakeFollowerPlan(s, ComputeDesign(s, BuildGraphModel(s.graph)), 2);
  ASSERT_EQ(plan.first_period, (std::vector<long long>{0, 10}));
  // Follower 2 hears 5 at first (edge 2-5), then 1 (weight 2) and 3: the union is 1, 3, 5.
  ASSERT_EQ(plan.Union().size(), 3U);
  EXPECT_EQ(plan.Union()[0].j, 1);
  EXPECT_EQ(plan.Union()[1].j, 3);
  EXPECT_EQ(plan.Union()[2].j, 5);
  const FollowerConfig& before = plan.At(9);
  const FollowerConfig& after = plan.At(10);
  EXPECT_EQ(before.neighbours[0].weight, 0.0);
  EXPECT_EQ(before.neighbours[2].weight, 1.0);
  EXPECT_EQ(before.b, 1.0);
  EXPECT_EQ(after.neighbours[0].weight, 2.0);
  EXPECT_EQ(after.neighbours[1].weight, 1.0);
  EXPECT_EQ(after.neighbours[2].weight, 0.0);
  EXPECT_EQ(after.b, 0.0);
  EXPECT_TRUE(plan.HearsLeader());
  EXPECT_EQ(LeaderLinksOverSchedule(s.graph), 2);                        // 1 and 2 (2 in the first graph only)
  EXPECT_EQ(ListenersOverSchedule(BuildScheduleModels(s.graph), 2), 3);  // 5, then 1 and 3
}

TEST(SwitchingDesign, GainsUseTheSmallestLambdaAndBoundsCountFromTheLastSwitch) {
  // From t = 0 every follower hears the leader alone (M = I, lambda 1); from 0.02 s the paper's
  // graph, whose lambda_min is the root 0.29072 of l^3 - 8 l^2 + 16 l - 4 (docs/paper-notes.md item 7).
  Scenario s = PaperExample();
  const Graph paper = s.graph;
  s.graph.edges.clear();
  s.graph.leader_links.assign(5, 1.0);
  GraphPhase p;
  p.from = 0.02;
  p.edges = paper.edges;
  p.leader_links = paper.leader_links;
  s.graph.schedule = {p};
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  const double l = d.lambda_min;
  EXPECT_NEAR(l * l * l - 8 * l * l + 16 * l - 4, 0.0, 1e-12);
  EXPECT_NEAR(d.phase_lambda[0], 1.0, 1e-15);
  EXPECT_TRUE(d.AllConditionsHold());
  EXPECT_TRUE(d.not_guaranteed.empty());
  // t_s = 2000 periods of 1e-5 s; T_c1 = 0.1, T_c2 = 0.9; tracking from max(T'_o = 0, t_s + 1).
  const double ts = 2000 * 1e-5;
  EXPECT_DOUBLE_EQ(d.bound.observer_velocity, ts + 0.1);
  EXPECT_DOUBLE_EQ(d.bound.observer_position, ts + 0.1 + 0.9);
  EXPECT_DOUBLE_EQ(d.bound.tracking, ts + 1.0 + 1.0 + std::sqrt(2.0));
  // The non-autonomous protocol keeps no guarantee under switching.
  s.protocol = Protocol::kNonAutonomous;
  EXPECT_NE(ComputeDesign(s, BuildGraphModel(s.graph)).not_guaranteed.find("switches"), std::string::npos);
}

TEST(SwitchingSimulation, ASwitchToTheSameGraphChangesNoBit) {
  // Zero weights for the union's absent edges add exactly nothing (agent.h): a schedule that
  // switches to the graph already in force is the run without a schedule, bit for bit.
  Scenario s = PaperExample();
  s.simulation.duration = 0.02;
  const Trajectory plain = Simulated(s);
  GraphPhase same;
  same.from = 0.01;
  same.edges = s.graph.edges;
  same.leader_links = s.graph.leader_links;
  s.graph.schedule = {same};
  EXPECT_EQ(Simulated(s).rows, plain.rows);
}

TEST(SwitchingSimulation, TheRunFollowsTheGraphInForce) {
  // Before the switch the run is the fixed graph's, bit for bit; from the switch on the
  // estimates differ (every follower now hears the leader directly).
  Scenario s = PaperExample();
  s.simulation.duration = 0.02;
  const Trajectory plain = Simulated(s);
  s.graph.schedule = {AllHearTheLeader(0.01, 5)};
  const Trajectory switched = Simulated(s);
  ASSERT_EQ(switched.rows.size(), plain.rows.size());
  const std::size_t k_switch = 1000;  // 0.01 s at dt = 1e-5
  // Period k's row holds the estimates computed at k - 1, so rows 0..k_switch agree.
  for (std::size_t k = 0; k <= k_switch; ++k)
    for (std::size_t i = 0; i < 5; ++i) ASSERT_EQ(switched.rows[k * 5 + i], plain.rows[k * 5 + i]) << k;
  EXPECT_NE(switched.rows[(k_switch + 1) * 5 + 3], plain.rows[(k_switch + 1) * 5 + 3]);  // follower 4's estimate
}

}  // namespace
}  // namespace ftc
