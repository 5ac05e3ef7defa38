#include "ftc/design.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ftc {
namespace {

const Condition* Find(const Design& d, const std::string& name) {
  for (const auto& c : d.conditions) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

TEST(Design, TheoremGainsForThePaperExample) {
  const Scenario s = PaperExample();
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  // docs/paper-notes.md item 3: kappa_v >= 859.44, kappa_x >= 95.49 (N = 5, lambda = 0.2907, gamma = 4.99681).
  // The paper rounds lambda_min to 0.2907 (Section 6); the exact 0.290725 gives 859.37 and 95.486, so 0.1 / 0.01.
  EXPECT_NEAR(d.observer.kappa_v, 859.4, 0.1);
  EXPECT_NEAR(d.observer.kappa_x, 95.49, 0.01);
  EXPECT_DOUBLE_EQ(d.observer.kappa_v * d.observer.zeta_v, 4.0);
  EXPECT_EQ(d.observer.zeta_x, 0.0);
  ASSERT_EQ(d.controller.size(), 5u);
  for (const auto& c : d.controller) EXPECT_DOUBLE_EQ(c.zeta, 5.0);  // u0max + delta_i = 4 + 1
  EXPECT_TRUE(d.AllConditionsHold());
  EXPECT_TRUE(d.gains_from_theorem);
}

TEST(Design, ADirectedGraphIsNeverGuaranteed) {
  // Two followers, 2 hears 1, 1 hears the leader: lambda_P = (5 - sqrt 10) / 8 (graph_test.cc,
  // by hand). The gains use it where the paper uses lambda_min(M), and no bound is guaranteed.
  Scenario s = PaperExample();
  s.followers.resize(2);
  s.graph.n = 2;
  s.graph.directed = true;
  s.graph.edges = {{2, 1, 1.0}};
  s.graph.leader_links = {1.0, 0.0};
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  const double lambda_p = (5.0 - std::sqrt(10.0)) / 8.0;
  EXPECT_TRUE(d.directed);
  EXPECT_NEAR(d.observer.kappa_v, 2.0 * d.gamma_rho / (lambda_p * s.observer.deadline_velocity), 1e-9);
  EXPECT_NE(d.not_guaranteed.find("directed"), std::string::npos);
  EXPECT_FALSE(d.AllConditionsHold());
  const Condition* sym = Find(d, "M symmetric (undirected graph)");
  ASSERT_NE(sym, nullptr);
  EXPECT_FALSE(sym->holds);
  // The undirected paper example says nothing of the kind.
  EXPECT_TRUE(ComputeDesign(PaperExample(), BuildGraphModel(PaperExample().graph)).not_guaranteed.empty());
}

TEST(Design, PrintedGainsViolateTheTheorem) {
  Scenario s = PaperExample();
  s.observer.kappa_x = 3.53;
  s.observer.kappa_v = 31.82;
  s.observer.zeta_v = 0.0678;
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  EXPECT_FALSE(d.gains_from_theorem);
  EXPECT_FALSE(d.AllConditionsHold());
  const Condition* kv = Find(d, "kappa_v >= N gamma(rho) / (lambda_min T_c1)");
  ASSERT_NE(kv, nullptr);
  EXPECT_FALSE(kv->holds);
  const Condition* prod = Find(d, "kappa_v zeta_v >= u0max");
  ASSERT_NE(prod, nullptr);
  EXPECT_FALSE(prod->holds);
  EXPECT_NEAR(prod->lhs, 2.157, 5e-4);  // docs/paper-notes.md item 3
  EXPECT_FALSE(Find(d, "kappa_x >= N gamma(rho) / (lambda_min T_c2)")->holds);
}

TEST(Design, ControllerZetaBelowTheDisturbanceIsFlagged) {
  Scenario s = PaperExample();
  s.controller.zeta = 4.5;
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  const Condition* c = Find(d, "zeta_3 >= u0max + delta_3");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->holds);
}

TEST(Design, DeclaredBoundBelowTheSignalIsFlagged) {
  Scenario s = PaperExample();
  s.leader.u_max = 3.0;  // u0 = 4 cos(2t) reaches 4
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  EXPECT_FALSE(Find(d, "leader |u0(t)| <= u0max")->holds);
}

TEST(Design, Bounds) {
  Scenario s = PaperExample();
  Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  EXPECT_DOUBLE_EQ(d.bound.observer_velocity, 0.1);
  EXPECT_DOUBLE_EQ(d.bound.observer_position, 1.0);
  EXPECT_DOUBLE_EQ(d.bound_paper.tracking, 2.0);
  EXPECT_NEAR(d.bound.tracking, 1.0 + std::sqrt(2.0), 1e-15);  // docs/paper-notes.md item 5
  s.protocol = Protocol::kNonAutonomous;
  d = ComputeDesign(s, BuildGraphModel(s.graph));
  EXPECT_NEAR(d.bound_paper.tracking, 1.8656, 5e-5);  // eta_3 T_c3, paper
  EXPECT_NEAR(d.bound.tracking, 2.252, 5e-4);         // eta_3 (That_c2 + sqrt 2 That_c1), docs/paper-notes.md item 6
  // T_o = eta_1 T_c1 + eta_2 T_c2 = 0.9907 (paper: T_2 = 0.9891 with slack 0.0016).
  EXPECT_NEAR(d.bound.observer_position, 0.9907, 5e-5);
  EXPECT_NEAR(d.schedule.g2.t0, d.schedule.g1.WindowEnd(), 1e-15);  // t0' = t0 + eta_1 T_c1
}

// Theorem 3's gain conditions on what remains of the paper's graph without follower 4
// (N' = 4, lambda' = (3 - sqrt 5) / 2, graph_test.cc): kappa_v >= N' gamma(rho) / (lambda' T_c1).
TEST(Design, ObserverGainConditionsOnARemainingGraph) {
  const Scenario s = PaperExample();
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  const double lambda = (3.0 - std::sqrt(5.0)) / 2.0;
  const auto c = ObserverGainConditions(s, d, 4, lambda);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_DOUBLE_EQ(c[1].rhs, 4.0 * d.gamma_rho / (lambda * s.observer.deadline_velocity));
  EXPECT_DOUBLE_EQ(c[0].rhs, 4.0 * d.gamma_rho / (lambda * s.observer.deadline_position));
  EXPECT_TRUE(c[0].holds && c[1].holds);  // fewer followers, larger lambda: the old gains suffice
  // The scenario's own graph: exactly ComputeDesign's minima, which the theorem's gains meet.
  EXPECT_DOUBLE_EQ(ObserverGainConditions(s, d, 5, d.lambda_min)[1].rhs, d.kappa_v_min);
  // A follower cut off (lambda 0): no gain is enough.
  for (const auto& cond : ObserverGainConditions(s, d, 4, 0.0)) EXPECT_FALSE(cond.holds);
}

}  // namespace
}  // namespace ftc
