#pragma once
// Communication graph of the followers and the leader (paper, Section 2.1).
//
//   A = [a_ij]  weighted adjacency of the follower graph: a_ij > 0 iff follower i hears j;
//               undirected (the paper's setting): a_ij = a_ji
//   Q = Delta - A,  Delta = diag(d_i),  d_i = sum_j a_ij      (Laplacian; rows sum to zero)
//   B = diag(b_1..b_N),  b_i > 0 iff follower i hears the leader
//   M = Q + B                                                  (symmetric positive definite
//                                                               iff every follower is reachable
//                                                               from the leader; Lemma in 2.1)
//
// Directed graphs (`graph.directed: true`, beyond the paper): M is not symmetric, and the
// paper's Theorem 3, whose condition is on lambda_min(M), does not apply. M is then a
// nonsingular M-matrix iff every follower is reachable from the leader along directed edges
// (a directed spanning tree rooted at the leader). For such an M, with q = M^-1 1 > 0 and
// p = M^-T 1 > 0, P = diag(p_i / q_i) makes P M + M^T P positive definite (the diagonal
// Lyapunov lemma for M-matrices: Zhang, Lewis and Qu, IEEE Trans. Ind. Electron. 59(7), 2012,
// Lemma 3; Qu, Cooperative Control of Dynamical Systems, 2009, Thm 4.25). The design uses
//   lambda_P = lambda_min(P M + M^T P) / (2 lambda_max(P))
// where the paper uses lambda_min(M): a heuristic (no theorem of the paper covers it; docs/
// directed-graphs.md), which equals lambda_min(M) when M is symmetric (then p = q and P = I).
//
// Followers are numbered 1..N as in the paper; the leader is agent 0.

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace ftc {

struct Edge {
  int i = 0;  ///< follower index, 1..N (directed: the follower that hears j)
  int j = 0;  ///< follower index, 1..N (directed: the follower i hears)
  double weight = 1.0;
};

/// One neighbour j of a follower with weight a_ij.
struct Neighbour {
  int j = 0;
  double weight = 1.0;
};

/// A graph that takes over at time `from` (`graph.schedule`, beyond the paper): piecewise-
/// constant switching topologies. It holds from period SwitchPeriod(from, h) (agent.h) on,
/// until the next one takes over.
struct GraphPhase {
  double from = 0.0;                 ///< s, > 0, increasing along the schedule
  std::vector<Edge> edges;           ///< as Graph::edges
  std::vector<double> leader_links;  ///< b_i, size N
};

/// The graph as the user gives it: N followers, undirected edges, leader links b_i.
struct Graph {
  int n = 0;                         ///< number of followers N
  std::vector<Edge> edges;           ///< follower edges: undirected, or [i, j] = i hears j
  std::vector<double> leader_links;  ///< b_i, size N, index i-1
  bool directed = false;             ///< edges are one-way (beyond the paper, see above)
  /// Switches: edges and leader_links above hold from t = 0, schedule[p] from schedule[p].from.
  std::vector<GraphPhase> schedule;
};

/// Phase p of a graph's schedule as a graph of its own (no schedule): p = 0 is the graph of
/// t = 0, p >= 1 is schedule[p - 1]. Precondition p <= g.schedule.size().
Graph PhaseGraph(const Graph& g, std::size_t p);

/// The validated graph with everything derived from it. Value type.
struct GraphModel {
  int n = 0;
  Eigen::MatrixXd adjacency;                       ///< A
  Eigen::MatrixXd laplacian;                       ///< Q
  Eigen::MatrixXd m;                               ///< M = Q + B
  std::vector<double> b;                           ///< b_i, index i-1
  std::vector<std::vector<Neighbour>> neighbours;  ///< index i-1: the j that i hears (a_ij > 0), ascending j
  std::vector<std::vector<Neighbour>> listeners;   ///< index j-1: the i that hear j (a_ij > 0), ascending i
  bool directed = false;
  /// What the design uses: lambda_min(M) when undirected; lambda_P (above) when directed.
  double lambda_min = 0.0;
  /// Directed graphs only (0 otherwise): min Re(eig M) (> 0 for a reachable graph), and
  /// lambda_min((M + M^T) / 2), which may be <= 0 even then.
  double min_real_eigenvalue = 0.0;
  double lambda_symmetric_part = 0.0;
};

/// Validates and derives. Errors name the offending edge or follower; empty on success.
/// Checks: N >= 1, indices in 1..N, no self-loops, no duplicate edge, finite weights > 0,
/// b_i finite >= 0, every follower reachable from the leader (=> M positive definite; directed:
/// along edges from the heard to the hearer, => M a nonsingular M-matrix). With a schedule,
/// every phase is checked the same way (errors name "graph.schedule[p]..."), and the times
/// must be finite, > 0 and increasing.
std::vector<std::string> ValidateGraph(const Graph& g);

/// Builds the model of the graph of t = 0 (the schedule is validated, not modelled: see
/// BuildScheduleModels). Precondition: ValidateGraph(g) is empty (throws std::invalid_argument
/// with the first error otherwise).
GraphModel BuildGraphModel(const Graph& g);

/// The model of every phase, 0 (the graph of t = 0) first. Same precondition.
std::vector<GraphModel> BuildScheduleModels(const Graph& g);

/// lambda_min of a symmetric matrix (SelfAdjointEigenSolver, minCoeff: the order of the
/// eigenvalues is not relied upon).
double LambdaMin(const Eigen::MatrixXd& symmetric);

/// lambda_P of a nonsingular M-matrix m (above); <= 0 when m is singular or P is not positive.
double LambdaP(const Eigen::MatrixXd& m);

/// What remains of the graph when the followers `lost` (1..N) leave a run: the remaining
/// followers, those of them that no path avoiding the lost ones connects to a follower with
/// b_i > 0 (Section 2.1's reachability condition on the remaining graph), and lambda_min of
/// M' = Q' + B' over the remaining followers, Q' the Laplacian of the edges between them
/// (0 when one is cut off: M' is then singular; lambda_P of M' on a directed graph).
struct RemainingGraph {
  std::vector<int> followers;  ///< remaining, ascending
  std::vector<int> cut_off;    ///< remaining, without a path to the leader, ascending
  double lambda_min = 0.0;
};
RemainingGraph Remaining(const GraphModel& g, const std::vector<int>& lost);
/// The same over the phases `from`.. of a switching graph (BuildScheduleModels; a fixed graph
/// has one): a follower is cut off when it is in one of them, and lambda_min is the smallest
/// over them, the one Theorem 3's gain conditions must meet on each phase's graph
/// (docs/switching.md). The phases before `from` are over and do not count.
RemainingGraph Remaining(const std::vector<GraphModel>& phases, const std::vector<int>& lost, std::size_t from = 0);
/// The phase of `g`'s schedule in force in period k at period h: 0 before the first switch.
std::size_t PhaseAt(const Graph& g, long long k, double h);

/// A random connected graph on n followers: a random spanning tree plus extra_edges random
/// edges, leader linked to `leader_links` followers. Deterministic for a seed. For benchmarks
/// and property tests.
Graph RandomConnectedGraph(int n, int extra_edges, int leader_links, unsigned seed);

}  // namespace ftc
