#pragma once
// Communication graph of the followers and the leader (paper, Section 2.1).
//
//   A = [a_ij]  weighted adjacency of the (undirected) follower graph, a_ij = a_ji >= 0
//   Q = Delta - A,  Delta = diag(d_i),  d_i = sum_j a_ij      (Laplacian; rows sum to zero)
//   B = diag(b_1..b_N),  b_i > 0 iff follower i hears the leader
//   M = Q + B                                                  (symmetric positive definite
//                                                               iff every follower is reachable
//                                                               from the leader; Lemma in 2.1)
//
// Followers are numbered 1..N as in the paper; the leader is agent 0.

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace ftc {

struct Edge {
  int i = 0;  ///< follower index, 1..N
  int j = 0;  ///< follower index, 1..N
  double weight = 1.0;
};

/// One neighbour j of a follower with weight a_ij.
struct Neighbour {
  int j = 0;
  double weight = 1.0;
};

/// The graph as the user gives it: N followers, undirected edges, leader links b_i.
struct Graph {
  int n = 0;                         ///< number of followers N
  std::vector<Edge> edges;           ///< undirected follower edges
  std::vector<double> leader_links;  ///< b_i, size N, index i-1
};

/// The validated graph with everything derived from it. Value type.
struct GraphModel {
  int n = 0;
  Eigen::MatrixXd adjacency;                       ///< A
  Eigen::MatrixXd laplacian;                       ///< Q
  Eigen::MatrixXd m;                               ///< M = Q + B
  std::vector<double> b;                           ///< b_i, index i-1
  std::vector<std::vector<Neighbour>> neighbours;  ///< index i-1, ascending j
  double lambda_min = 0.0;                         ///< lambda_min(M)
};

/// Validates and derives. Errors name the offending edge or follower; empty on success.
/// Checks: N >= 1, indices in 1..N, no self-loops, no duplicate edge, finite weights > 0,
/// b_i finite >= 0, every follower reachable from the leader (=> M positive definite).
std::vector<std::string> ValidateGraph(const Graph& g);

/// Builds the model. Precondition: ValidateGraph(g) is empty (throws std::invalid_argument
/// with the first error otherwise).
GraphModel BuildGraphModel(const Graph& g);

/// lambda_min of a symmetric matrix (SelfAdjointEigenSolver, minCoeff: the order of the
/// eigenvalues is not relied upon).
double LambdaMin(const Eigen::MatrixXd& symmetric);

/// What remains of the graph when the followers `lost` (1..N) leave a run: the remaining
/// followers, those of them that no path avoiding the lost ones connects to a follower with
/// b_i > 0 (Section 2.1's reachability condition on the remaining graph), and lambda_min of
/// M' = Q' + B' over the remaining followers, Q' the Laplacian of the edges between them
/// (0 when one is cut off: M' is then singular).
struct RemainingGraph {
  std::vector<int> followers;  ///< remaining, ascending
  std::vector<int> cut_off;    ///< remaining, without a path to the leader, ascending
  double lambda_min = 0.0;
};
RemainingGraph Remaining(const GraphModel& g, const std::vector<int>& lost);

/// A random connected graph on n followers: a random spanning tree plus extra_edges random
/// edges, leader linked to `leader_links` followers. Deterministic for a seed. For benchmarks
/// and property tests.
Graph RandomConnectedGraph(int n, int extra_edges, int leader_links, unsigned seed);

}  // namespace ftc
