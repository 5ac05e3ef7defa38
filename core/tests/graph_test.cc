#include "ftc/graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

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

// ---- Directed graphs (graph.h): [i, j] means i hears j. ----

/// The directed example's graph (scenarios/directed-example.yaml): the leader reaches 1 and 2;
/// 3 hears 1, 4 hears 3, 5 hears 4 and 2, 1 hears 5.
Graph DirectedExample() {
  Graph g;
  g.n = 5;
  g.directed = true;
  g.edges = {{3, 1, 1.0}, {4, 3, 1.0}, {5, 4, 1.0}, {5, 2, 1.0}, {1, 5, 1.0}};
  g.leader_links = {1.0, 1.0, 0.0, 0.0, 0.0};
  return g;
}

TEST(DirectedGraph, ReachabilityFollowsTheDirection) {
  Graph g;
  g.n = 2;
  g.leader_links = {0.0, 1.0};
  g.edges = {{1, 2, 1.0}};  // 1 hears 2, which hears the leader: both reached
  g.directed = true;
  EXPECT_TRUE(ValidateGraph(g).empty());
  g.edges = {{2, 1, 1.0}};  // 2 hears 1, and nobody carries the leader's state to 1
  const auto errors = ValidateGraph(g);
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_NE(errors[0].find("follower 1 is not reachable from the leader (no directed path"), std::string::npos)
      << errors[0];
  g.directed = false;  // the same edge, undirected, reaches 1
  EXPECT_TRUE(ValidateGraph(g).empty());
}

TEST(DirectedGraph, BothDirectionsAreTwoEdgesButOneTwiceIsAnError) {
  Graph g;
  g.n = 2;
  g.leader_links = {1.0, 0.0};
  g.directed = true;
  g.edges = {{1, 2, 1.0}, {2, 1, 2.0}};
  EXPECT_TRUE(ValidateGraph(g).empty());
  g.edges.push_back({2, 1, 1.0});
  EXPECT_TRUE(
      AnyContains(ValidateGraph(g), "graph.edges[3]: edge 3 (2-1): duplicate edge (follower 2 already hears 1)"));
}

TEST(DirectedGraph, NeighboursAreWhoAFollowerHearsListenersWhoHearsIt) {
  const GraphModel m = BuildGraphModel(DirectedExample());
  EXPECT_TRUE(m.directed);
  EXPECT_EQ(m.adjacency(2, 0), 1.0);                                    // a_31: 3 hears 1
  EXPECT_EQ(m.adjacency(0, 2), 0.0);                                    // 1 does not hear 3
  EXPECT_LT(m.laplacian.rowwise().sum().cwiseAbs().maxCoeff(), 1e-15);  // Q = Delta - A, row sums
  ASSERT_EQ(m.neighbours[4].size(), 2U);                                // 5 hears 2 and 4
  EXPECT_EQ(m.neighbours[4][0].j, 2);
  EXPECT_EQ(m.neighbours[4][1].j, 4);
  EXPECT_TRUE(m.neighbours[1].empty());  // 2 hears the leader only
  ASSERT_EQ(m.listeners[0].size(), 1U);  // 3 hears 1
  EXPECT_EQ(m.listeners[0][0].j, 3);
  ASSERT_EQ(m.listeners[1].size(), 1U);  // 5 hears 2
  EXPECT_EQ(m.listeners[1][0].j, 5);
}

TEST(DirectedGraph, LambdaPOfATwoFollowerChainByHand) {
  // Follower 1 hears the leader (b1 = 1), follower 2 hears 1: M = [[1, 0], [-1, 1]].
  // q = M^-1 1 = (1, 2), p = M^-T 1 = (2, 1), P = diag(2, 1/2), P M + M^T P = [[4, -1/2],
  // [-1/2, 1]] with eigenvalues (5 +- sqrt 10) / 2; lambda_max(P) = 2, so
  // lambda_P = (5 - sqrt 10) / 8. The tolerance is the eigensolver's rounding.
  Graph g;
  g.n = 2;
  g.directed = true;
  g.edges = {{2, 1, 1.0}};
  g.leader_links = {1.0, 0.0};
  const GraphModel m = BuildGraphModel(g);
  EXPECT_NEAR(m.lambda_min, (5.0 - std::sqrt(10.0)) / 8.0, 1e-14);
  EXPECT_NEAR(m.min_real_eigenvalue, 1.0, 1e-14);    // M is triangular: eigenvalues 1, 1
  EXPECT_NEAR(m.lambda_symmetric_part, 0.5, 1e-14);  // (M + M^T)/2 = [[1, -1/2], [-1/2, 1]]
}

TEST(DirectedGraph, LambdaPIsLambdaMinOnASymmetricM) {
  // P = I when M = M^T (p = q), so the heuristic is the paper's lambda_min there.
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const GraphModel m = BuildGraphModel(RandomConnectedGraph(4 + static_cast<int>(seed), 3, 2, seed));
    EXPECT_NEAR(LambdaP(m.m), m.lambda_min, 1e-12 * std::max(1.0, m.lambda_min));
  }
}

TEST(DirectedGraph, PMPlusMTPIsPositiveDefiniteOnRandomSpanningTrees) {
  // The M-matrix lemma behind lambda_P, checked where it matters: random digraphs whose
  // followers all hear the leader through a directed spanning tree, plus random extra edges.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 9;
    Graph g;
    g.n = n;
    g.directed = true;
    g.leader_links.assign(static_cast<std::size_t>(n), 0.0);
    g.leader_links[0] = 1.0;
    std::set<std::pair<int, int>> present;
    for (int i = 2; i <= n; ++i) {  // i hears some earlier follower: a tree rooted at 1
      const int j = std::uniform_int_distribution<int>(1, i - 1)(rng);
      g.edges.push_back({i, j, std::uniform_real_distribution<double>(0.1, 3.0)(rng)});
      present.insert({i, j});
    }
    for (int e = 0; e < n; ++e) {
      const int i = std::uniform_int_distribution<int>(1, n)(rng);
      const int j = std::uniform_int_distribution<int>(1, n)(rng);
      if (i == j || !present.insert({i, j}).second) continue;
      g.edges.push_back({i, j, std::uniform_real_distribution<double>(0.1, 3.0)(rng)});
    }
    const GraphModel m = BuildGraphModel(g);
    EXPECT_GT(m.lambda_min, 0.0) << "trial " << trial;
    EXPECT_GT(m.min_real_eigenvalue, 0.0) << "trial " << trial;
  }
}

TEST(DirectedGraph, LosingAFollowerCutsOffOnlyThoseThatHearThroughIt) {
  // Without 3, follower 4 (which hears 3 only) is cut off; 5 still hears 2, which hears the
  // leader. Undirected, 4 would still reach the leader through 5.
  const RemainingGraph r = Remaining(BuildGraphModel(DirectedExample()), {3});
  EXPECT_EQ(r.cut_off, (std::vector<int>{4}));
  Graph u = DirectedExample();
  u.directed = false;
  EXPECT_TRUE(Remaining(BuildGraphModel(u), {3}).cut_off.empty());
}

}  // namespace
}  // namespace ftc
