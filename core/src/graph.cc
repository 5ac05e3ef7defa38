#include "ftc/graph.h"

#include "ftc/agent.h"  // SwitchPeriod

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

namespace ftc {

Graph PhaseGraph(const Graph& g, std::size_t p) {
  Graph out;
  out.n = g.n;
  out.directed = g.directed;
  if (p == 0) {
    out.edges = g.edges;
    out.leader_links = g.leader_links;
  } else {
    out.edges = g.schedule.at(p - 1).edges;
    out.leader_links = g.schedule.at(p - 1).leader_links;
  }
  return out;
}

namespace {
std::vector<std::string> ValidateOneGraph(const Graph& g);
}  // namespace

std::vector<std::string> ValidateGraph(const Graph& g) {
  std::vector<std::string> errors = ValidateOneGraph(PhaseGraph(g, 0));
  for (std::size_t p = 1; p <= g.schedule.size() && g.n >= 1; ++p) {
    const std::string at = "graph.schedule[" + std::to_string(p) + "]";
    const double from = g.schedule[p - 1].from;
    const double before = p == 1 ? 0.0 : g.schedule[p - 2].from;
    if (!std::isfinite(from) || from <= before) {
      std::ostringstream w;
      w << at << ".from: must be finite and after " << (p == 1 ? "0" : "the previous entry's from") << " (got " << from
        << ")";
      errors.push_back(w.str());
    }
    // The same checks as the graph of t = 0, their paths moved under the schedule entry.
    for (std::string e : ValidateOneGraph(PhaseGraph(g, p))) {
      if (e.rfind("graph", 0) == 0) e.replace(0, 5, at);
      errors.push_back(e);
    }
  }
  return errors;
}

namespace {

std::vector<std::string> ValidateOneGraph(const Graph& g) {
  std::vector<std::string> errors;
  if (g.n < 1) {
    errors.push_back("graph: there must be at least one follower (N = " + std::to_string(g.n) + ")");
    return errors;
  }
  if (static_cast<int>(g.leader_links.size()) != g.n) {
    errors.push_back("graph: leader links have " + std::to_string(g.leader_links.size()) +
                     " entries, expected N = " + std::to_string(g.n));
    return errors;
  }
  std::set<std::pair<int, int>> seen;
  std::vector<std::vector<int>> adj(g.n + 1);
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const Edge& ed = g.edges[e];
    std::ostringstream where;
    // The field path first (the scenario reader names its line from it), then the edge.
    where << "graph.edges[" << e + 1 << "]: edge " << e + 1 << " (" << ed.i << "-" << ed.j << ")";
    if (ed.i < 1 || ed.i > g.n || ed.j < 1 || ed.j > g.n) {
      errors.push_back(where.str() + ": follower index out of range 1.." + std::to_string(g.n));
      continue;
    }
    if (ed.i == ed.j) {
      errors.push_back(where.str() + ": self-loop on follower " + std::to_string(ed.i));
      continue;
    }
    if (!std::isfinite(ed.weight) || ed.weight <= 0.0) {
      std::ostringstream w;
      w << where.str() << ": weight must be finite and > 0 (got " << ed.weight << ")";
      errors.push_back(w.str());
      continue;
    }
    // Undirected: {i, j} once. Directed: [i, j] (i hears j) once; [j, i] is another edge.
    const std::pair<int, int> key =
        g.directed ? std::make_pair(ed.i, ed.j) : std::make_pair(std::min(ed.i, ed.j), std::max(ed.i, ed.j));
    if (!seen.insert(key).second) {
      errors.push_back(where.str() + (g.directed ? ": duplicate edge (follower " + std::to_string(ed.i) +
                                                       " already hears " + std::to_string(ed.j) + ")"
                                                 : ": duplicate edge (the graph is undirected; give each edge once)"));
      continue;
    }
    // adj[j]: who information reaches from j (i hears j), the direction of reachability.
    adj[ed.j].push_back(ed.i);
    if (!g.directed) adj[ed.i].push_back(ed.j);
  }
  std::vector<int> frontier;
  std::vector<bool> reached(g.n + 1, false);
  for (int i = 1; i <= g.n; ++i) {
    const double b = g.leader_links[i - 1];
    if (!std::isfinite(b) || b < 0.0) {
      std::ostringstream w;
      w << "graph.leader_links." << i << ": leader link b_" << i << " must be finite and >= 0 (got " << b << ")";
      errors.push_back(w.str());
    } else if (b > 0.0) {
      reached[i] = true;
      frontier.push_back(i);
    }
  }
  if (frontier.empty()) {
    errors.push_back("graph.leader_links: no follower hears the leader (every b_i = 0); M = Q + B is singular");
    return errors;
  }
  while (!frontier.empty()) {
    const int i = frontier.back();
    frontier.pop_back();
    for (int j : adj[i]) {
      if (!reached[j]) {
        reached[j] = true;
        frontier.push_back(j);
      }
    }
  }
  for (int i = 1; i <= g.n; ++i) {
    if (reached[i]) continue;
    if (g.directed) {
      errors.push_back("graph.edges: follower " + std::to_string(i) +
                       " is not reachable from the leader (no directed path leader -> ... -> " + std::to_string(i) +
                       "; an edge [i, j] means i hears j): the graph has no directed spanning tree rooted at the "
                       "leader, and M = Q + B is singular");
    } else {
      errors.push_back("graph.edges: follower " + std::to_string(i) +
                       " is not reachable from the leader (no path of edges to a follower with b_i > 0); "
                       "M = Q + B would not be positive definite");
    }
  }
  return errors;
}

}  // namespace

double LambdaMin(const Eigen::MatrixXd& symmetric) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(symmetric, Eigen::EigenvaluesOnly);
  return solver.eigenvalues().minCoeff();
}

double LambdaP(const Eigen::MatrixXd& m) {
  const Eigen::Index n = m.rows();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(m);
  if (!std::isfinite(lu.determinant()) || lu.determinant() == 0.0) return 0.0;
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
  const Eigen::VectorXd q = lu.solve(ones);              // M q = 1
  const Eigen::VectorXd p = lu.transpose().solve(ones);  // M^T p = 1
  if (q.minCoeff() <= 0.0 || p.minCoeff() <= 0.0) return 0.0;
  const Eigen::VectorXd diag = p.cwiseQuotient(q);
  const Eigen::MatrixXd pm = diag.asDiagonal() * m;
  return LambdaMin(pm + pm.transpose()) / (2.0 * diag.maxCoeff());
}

namespace {

/// lambda_min(M) of a symmetric M; lambda_P of a directed graph's M.
double DesignLambda(const Eigen::MatrixXd& m, bool directed) {
  return directed ? LambdaP(m) : LambdaMin(m);
}

}  // namespace

GraphModel BuildGraphModel(const Graph& g) {
  const auto errors = ValidateGraph(g);
  if (!errors.empty()) throw std::invalid_argument(errors.front());
  GraphModel model;
  model.n = g.n;
  model.adjacency = Eigen::MatrixXd::Zero(g.n, g.n);
  for (const Edge& e : g.edges) {
    model.adjacency(e.i - 1, e.j - 1) = e.weight;
    if (!g.directed) model.adjacency(e.j - 1, e.i - 1) = e.weight;
  }
  model.directed = g.directed;
  const Eigen::VectorXd degree = model.adjacency.rowwise().sum();
  model.laplacian = Eigen::MatrixXd(degree.asDiagonal()) - model.adjacency;
  model.b = g.leader_links;
  Eigen::VectorXd bvec(g.n);
  for (int i = 0; i < g.n; ++i) bvec(i) = g.leader_links[i];
  model.m = model.laplacian + Eigen::MatrixXd(bvec.asDiagonal());
  model.neighbours.assign(g.n, {});
  model.listeners.assign(g.n, {});
  for (int i = 0; i < g.n; ++i) {
    for (int j = 0; j < g.n; ++j) {
      if (model.adjacency(i, j) > 0.0) model.neighbours[i].push_back({j + 1, model.adjacency(i, j)});
      if (model.adjacency(j, i) > 0.0) model.listeners[i].push_back({j + 1, model.adjacency(j, i)});
    }
  }
  model.lambda_min = DesignLambda(model.m, g.directed);
  if (g.directed) {
    model.min_real_eigenvalue = Eigen::EigenSolver<Eigen::MatrixXd>(model.m, false).eigenvalues().real().minCoeff();
    model.lambda_symmetric_part = LambdaMin(0.5 * (model.m + model.m.transpose()));
  }
  return model;
}

std::vector<GraphModel> BuildScheduleModels(const Graph& g) {
  const auto errors = ValidateGraph(g);
  if (!errors.empty()) throw std::invalid_argument(errors.front());
  std::vector<GraphModel> models;
  for (std::size_t p = 0; p <= g.schedule.size(); ++p) models.push_back(BuildGraphModel(PhaseGraph(g, p)));
  return models;
}

RemainingGraph Remaining(const GraphModel& g, const std::vector<int>& lost) {
  std::vector<bool> gone(static_cast<std::size_t>(g.n) + 1, false);
  for (int i : lost) {
    if (i >= 1 && i <= g.n) gone[static_cast<std::size_t>(i)] = true;
  }
  RemainingGraph r;
  std::vector<bool> reached(gone.size(), false);
  std::vector<int> frontier;
  for (int i = 1; i <= g.n; ++i) {
    if (gone[static_cast<std::size_t>(i)]) continue;
    r.followers.push_back(i);
    if (g.b[static_cast<std::size_t>(i - 1)] > 0.0) {
      reached[static_cast<std::size_t>(i)] = true;
      frontier.push_back(i);
    }
  }
  while (!frontier.empty()) {
    const int i = frontier.back();
    frontier.pop_back();
    for (const Neighbour& nb : g.listeners[static_cast<std::size_t>(i - 1)]) {  // information flows to them
      const auto j = static_cast<std::size_t>(nb.j);
      if (!gone[j] && !reached[j]) {
        reached[j] = true;
        frontier.push_back(nb.j);
      }
    }
  }
  for (int i : r.followers) {
    if (!reached[static_cast<std::size_t>(i)]) r.cut_off.push_back(i);
  }
  if (!r.cut_off.empty() || r.followers.empty()) return r;
  // M' = Q' + B': the degrees count the remaining edges only, so M' is not a submatrix of M.
  const auto m = static_cast<Eigen::Index>(r.followers.size());
  Eigen::MatrixXd mp = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index a = 0; a < m; ++a) {
    const int i = r.followers[static_cast<std::size_t>(a)];
    mp(a, a) = g.b[static_cast<std::size_t>(i - 1)];
    for (Eigen::Index c = 0; c < m; ++c) {
      const int j = r.followers[static_cast<std::size_t>(c)];
      const double w = g.adjacency(i - 1, j - 1);
      if (c == a || w == 0.0) continue;
      mp(a, c) = -w;
      mp(a, a) += w;
    }
  }
  r.lambda_min = DesignLambda(mp, g.directed);
  return r;
}

RemainingGraph Remaining(const std::vector<GraphModel>& phases, const std::vector<int>& lost, std::size_t from) {
  RemainingGraph all = Remaining(phases.at(from), lost);
  for (std::size_t p = from + 1; p < phases.size(); ++p) {
    const RemainingGraph r = Remaining(phases[p], lost);
    for (int i : r.cut_off) {
      if (std::find(all.cut_off.begin(), all.cut_off.end(), i) == all.cut_off.end()) all.cut_off.push_back(i);
    }
    all.lambda_min = std::min(all.lambda_min, r.lambda_min);
  }
  std::sort(all.cut_off.begin(), all.cut_off.end());
  if (!all.cut_off.empty()) all.lambda_min = 0.0;
  return all;
}

std::size_t PhaseAt(const Graph& g, long long k, double h) {
  std::size_t p = 0;
  while (p < g.schedule.size() && k >= SwitchPeriod(g.schedule[p].from, h)) ++p;
  return p;
}

Graph RandomConnectedGraph(int n, int extra_edges, int leader_links, unsigned seed) {
  std::mt19937 rng(seed);
  Graph g;
  g.n = n;
  g.leader_links.assign(n, 0.0);
  std::set<std::pair<int, int>> present;
  for (int i = 2; i <= n; ++i) {
    std::uniform_int_distribution<int> pick(1, i - 1);
    const int j = pick(rng);
    g.edges.push_back({j, i, 1.0});
    present.insert({j, i});
  }
  const long max_edges = static_cast<long>(n) * (n - 1) / 2;
  std::uniform_int_distribution<int> any(1, n);
  for (int e = 0; e < extra_edges && static_cast<long>(present.size()) < max_edges;) {
    int a = any(rng);
    int b = any(rng);
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    if (!present.insert({a, b}).second) continue;
    g.edges.push_back({a, b, 1.0});
    ++e;
  }
  const int links = std::max(1, std::min(leader_links, n));
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  for (int l = 0; l < links; ++l) g.leader_links[order[l]] = 1.0;
  return g;
}

}  // namespace ftc
