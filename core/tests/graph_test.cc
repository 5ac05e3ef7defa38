#include "ftc/graph.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ftc/scenario.h"

namespace ftc {
namespace {

bool AnyContains(const std::vector<std::string>& errors, const std::string& needle) {
  for (const auto& e : errors) {
    if (e.find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST(Graph, PaperExampleLambdaMin) {
  const GraphModel m = BuildGraphModel(PaperExample().graph);
  // docs/paper-notes.md item 7: lambda_min(Q + B) = 0.29072, a root of l^3 - 8 l^2 + 16 l - 4.
  const double l = m.lambda_min;
  EXPECT_NEAR(l, 0.2907, 5e-5);  // the paper prints 0.2907
  EXPECT_NEAR(l * l * l - 8 * l * l + 16 * l - 4, 0.0, 1e-12);
}

TEST(Graph, LaplacianRowsSumToZeroAndMIsPositiveDefinite) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const GraphModel m =
        BuildGraphModel(RandomConnectedGraph(3 + static_cast<int>(seed) * 2, static_cast<int>(seed), 2, seed));
    EXPECT_LT(m.laplacian.rowwise().sum().cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((m.m - m.m.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_GT(m.lambda_min, 0.0);
    Eigen::LLT<Eigen::MatrixXd> llt(m.m);
    EXPECT_EQ(llt.info(), Eigen::Success);
  }
}

TEST(Graph, NeighboursAscendingWithWeights) {
  Graph g;
  g.n = 3;
  g.edges = {{3, 1, 2.5}, {1, 2, 1.0}};
  g.leader_links = {0.0, 0.0, 1.0};
  const GraphModel m = BuildGraphModel(g);
  ASSERT_EQ(m.neighbours[0].size(), 2u);
  EXPECT_EQ(m.neighbours[0][0].j, 2);
  EXPECT_EQ(m.neighbours[0][1].j, 3);
  EXPECT_EQ(m.neighbours[0][1].weight, 2.5);
  EXPECT_EQ(m.m(0, 0), 3.5);
  EXPECT_EQ(m.m(2, 2), 3.5);  // degree 2.5 + b_3 = 1
}

TEST(Graph, ErrorsNameTheOffendingEdgeOrFollower) {
  Graph g;
  g.n = 4;
  g.leader_links = {1.0, 0.0, 0.0, 0.0};
  g.edges = {{1, 2, 1.0}, {2, 2, 1.0}, {1, 5, 1.0}, {2, 1, 1.0}, {1, 3, -1.0}};
  const auto errors = ValidateGraph(g);
  EXPECT_TRUE(AnyContains(errors, "edge 2 (2-2): self-loop on follower 2"));
  EXPECT_TRUE(AnyContains(errors, "edge 3 (1-5): follower index out of range"));
  EXPECT_TRUE(AnyContains(errors, "edge 4 (2-1): duplicate edge"));
  EXPECT_TRUE(AnyContains(errors, "edge 5 (1-3): weight must be finite and > 0"));
  EXPECT_TRUE(AnyContains(errors, "follower 3 is not reachable from the leader"));
  EXPECT_TRUE(AnyContains(errors, "follower 4 is not reachable from the leader"));
  EXPECT_FALSE(AnyContains(errors, "follower 2 is not reachable"));
}

TEST(Graph, NoLeaderLinkIsAnError) {
  Graph g;
  g.n = 2;
  g.edges = {{1, 2, 1.0}};
  g.leader_links = {0.0, 0.0};
  EXPECT_TRUE(AnyContains(ValidateGraph(g), "no follower hears the leader"));
  EXPECT_THROW(BuildGraphModel(g), std::invalid_argument);
}

TEST(Graph, NegativeLeaderLinkIsAnError) {
  Graph g;
  g.n = 1;
  g.leader_links = {-1.0};
  EXPECT_TRUE(AnyContains(ValidateGraph(g), "leader link b_1 must be finite and >= 0"));
}

// The paper's graph (edges 1-3, 1-4, 1-5, 2-5; b1 = b2 = 1) as followers leave a run
// (ftc run --on-agent-loss continue).
TEST(RemainingGraph, WithoutFollower4EveryOtherStillHearsTheLeader) {
  const RemainingGraph r = Remaining(BuildGraphModel(PaperExample().graph), {4});
  EXPECT_EQ(r.followers, (std::vector<int>{1, 2, 3, 5}));
  EXPECT_TRUE(r.cut_off.empty());
  // M' over 1, 2, 3, 5 = [[3,0,-1,-1],[0,2,0,-1],[-1,0,1,0],[-1,-1,0,2]] (follower 1 loses a
  // degree with edge 1-4). By hand, det(M' - l I) = (l - 1)(l - 4)(l^2 - 3 l + 1): the smallest
  // root is (3 - sqrt 5) / 2 = 0.381966 (checked by bisection on the cofactor determinant).
  // The tolerance is Eigen's eigensolver rounding.
  EXPECT_NEAR(r.lambda_min, (3.0 - std::sqrt(5.0)) / 2.0, 1e-12);
}

TEST(RemainingGraph, WithoutFollower1Follower3IsCutOff) {
  const RemainingGraph r = Remaining(BuildGraphModel(PaperExample().graph), {1});
  EXPECT_EQ(r.cut_off, (std::vector<int>{3, 4}));  // 3 and 4 hear the others through 1 only
  EXPECT_EQ(r.lambda_min, 0.0);
}

TEST(RemainingGraph, AFollowerWithItsOwnLeaderLinkStaysReachable) {
  // Without 5, follower 2 still hears the leader itself (b2 = 1); 1, 3, 4 through 1.
  EXPECT_TRUE(Remaining(BuildGraphModel(PaperExample().graph), {5}).cut_off.empty());
  // Without 1 and 2 nobody hears the leader.
  EXPECT_EQ(Remaining(BuildGraphModel(PaperExample().graph), {1, 2}).cut_off, (std::vector<int>{3, 4, 5}));
}

TEST(RemainingGraph, NothingLostIsTheWholeGraph) {
  const GraphModel g = BuildGraphModel(PaperExample().graph);
  const RemainingGraph r = Remaining(g, {});
  EXPECT_EQ(r.followers.size(), 5U);
  EXPECT_NEAR(r.lambda_min, g.lambda_min, 1e-12);
}

}  // namespace
}  // namespace ftc
