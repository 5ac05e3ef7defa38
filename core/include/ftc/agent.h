#pragma once
// One period of one agent: the step every driver runs (in-process simulator, lock-step over
// DDS, real-time loop), so that they can be compared exactly.
//
// Sampled-data semantics, period h, t_k = k h:
//   follower i at t_k: from its plant sample (x_i, v_i)(t_k), its estimate (xh_i, vh_i)^k, its
//     neighbours' estimates of period k and, if b_i > 0, the leader sample (x0, v0)(t_k),
//     computes (xh_i, vh_i)^{k+1} and the control u_i^k, held over [t_k, t_{k+1}).
//   plant: x' = v, v' = u + Delta(t), integrated over the period with `substeps` forward-Euler
//     steps of dt = h / substeps (substeps = 1 is the paper's forward Euler).
// With h = dt this is the paper's forward-Euler simulation: every state advanced from t_k.

#include <algorithm>
#include <cstddef>
#include <vector>

#include "ftc/controller.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/observer.h"
#include "ftc/scenario.h"
#include "ftc/signal.h"

namespace ftc {

struct PlantState {
  double x = 0.0;  ///< m
  double v = 0.0;  ///< m/s
};

/// What follower i needs besides its inputs: its gains, its links, its scheme.
struct FollowerConfig {
  int index = 1;  ///< i, 1..N
  ObserverGains observer;
  ControllerGains controller;
  GainSchedule schedule;
  double b = 0.0;                     ///< leader link b_i
  std::vector<Neighbour> neighbours;  ///< ascending j, with a_ij
  Scheme scheme = Scheme::kEuler;
  double controller_start = 0.0;  ///< T'_o; u = 0 before it
  double u0max = 0.0;             ///< the leader's input bound, m/s^2 (bounds late estimates' acceleration)
  /// Formation offset d_i, m: the controller acts on (x_i - d_i) - xhat_i, so x_i -> x0 + d_i.
  /// d_i = 0 computes x_i - 0 = x_i exactly: the paper's law, bit for bit.
  double offset = 0.0;
};

FollowerConfig MakeFollowerConfig(const Scenario& s, const Design& d, const GraphModel& g, int i);

/// The first period of a graph that takes over at `from` seconds (graph.schedule): the first
/// k with t_k = k h >= from (a from within 1e-9 periods of a period boundary is that period).
/// Every process computes it from the scenario alone, so all switch at the same period.
long long SwitchPeriod(double from, double h);

/// Follower i over a switching schedule (graph.h, GraphPhase): one FollowerConfig per phase,
/// each listing the union of i's neighbours over the schedule (ascending j) with the weights of
/// that phase, 0 where the edge is absent (0 a_ij adds exactly nothing to the observer's sums,
/// observer.h), and that phase's b_i. A driver reads the union once and steps period k with
/// At(k). Without a schedule there is one phase, MakeFollowerConfig's.
struct FollowerPlan {
  std::vector<long long> first_period;  ///< per phase, ascending, first_period[0] = 0
  std::vector<FollowerConfig> phases;
  /// The configuration in force at period k.
  [[nodiscard]] const FollowerConfig& At(long long k) const {
    std::size_t p = 0;
    while (p + 1 < first_period.size() && first_period[p + 1] <= k) ++p;
    return phases[p];
  }
  /// Neighbours over the whole schedule (every phase lists the same j, in the same order).
  [[nodiscard]] const std::vector<Neighbour>& Union() const { return phases.front().neighbours; }
  /// Whether i hears the leader in some phase (b_i > 0): it must read the leader's topic.
  [[nodiscard]] bool HearsLeader() const {
    return std::any_of(phases.begin(), phases.end(), [](const FollowerConfig& c) { return c.b > 0.0; });
  }
};

/// Follower i's plan for the scenario's schedule, from the model of each of its graphs
/// (ScheduleModels: built once for every follower, an eigenproblem each).
FollowerPlan MakeFollowerPlan(const Scenario& s, const Design& d, const std::vector<GraphModel>& models, int i);
/// The same, building the models itself (one follower's process).
FollowerPlan MakeFollowerPlan(const Scenario& s, const Design& d, int i);
/// The models of the scenario's graphs: {g} without a schedule (g is s.graph's model), else
/// BuildScheduleModels(s.graph).
std::vector<GraphModel> ScheduleModels(const Scenario& s, const GraphModel& g);

/// The followers that hear follower j in some phase (readers of its estimate topic).
/// `models`: ScheduleModels of the scenario, one per graph of the schedule.
int ListenersOverSchedule(const std::vector<GraphModel>& models, int j);
/// The followers with b_i > 0 in some phase (readers of the leader's topic).
int LeaderLinksOverSchedule(const Graph& g);

struct FollowerInput {
  PlantState plant;                               ///< own (x_i, v_i)(t_k)
  LeaderEstimate own;                             ///< own (xh_i, vh_i)^k
  const NeighbourEstimate* neighbours = nullptr;  ///< same order as FollowerConfig::neighbours
  std::size_t neighbour_count = 0;
  PlantState leader;  ///< (x0, v0)(t_k); read only if b > 0
};

struct FollowerOutput {
  LeaderEstimate next;  ///< (xh_i, vh_i)^{k+1}
  double u = 0.0;       ///< u_i^k, m/s^2
};

/// Euler: observer A + explicit law at the sample. Implicit: observer B* + controller C-ff
/// (docs/sampled-data.md). Equal, bit for bit, to FollowerObserve then FollowerControl.
FollowerOutput FollowerStep(const FollowerConfig& c, const FollowerInput& in, double t, double h);

/// The observer half: (xh, vh)^{k+1} from the own estimate, the neighbours' and the leader's
/// (in.plant is not read). A distributed driver can publish it before its plant sample arrives.
LeaderEstimate FollowerObserve(const FollowerConfig& c, const FollowerInput& in, double t, double h);

/// The controller half: u^k from the plant sample, the own estimate and the new one.
double FollowerControl(const FollowerConfig& c, const FollowerInput& in, const LeaderEstimate& next, double t,
                       double h);

/// Integrates one period of the double integrator under a held input u (plus the disturbance,
/// if given, evaluated at each sub-step's start), with `substeps` Euler steps of h / substeps.
PlantState PlantAdvance(PlantState s, double u, const Signal* disturbance, double t, double h, int substeps);

/// A late sample, predicted to now: a sample (x, v) taken `tau` seconds ago, carried along the
/// double integrator with a held acceleration a:
///   x(t + tau) = x + tau v + tau^2 a / 2,   v(t + tau) = v + tau a.
/// Real-time loops use it when the sample of the current period did not arrive in time (tau is a
/// whole number of periods; tau = 0 returns the sample unchanged, bit for bit).
inline PlantState PredictHeld(PlantState s, double a, double tau) {
  if (tau == 0.0) return s;
  return {s.x + tau * s.v + 0.5 * tau * tau * a, s.v + tau * a};
}

/// A late input of a real-time follower that is carried with a velocity only: the leader's
/// state (exogenous to every follower's loop) or a neighbour's estimate (inside the loop). The
/// follower's own plant sample is carried with the follower's own controls (CarryOwnPlant).
enum class LateInput { kLeader, kNeighbourEstimate };

/// The acceleration a late input is carried to t_k with (PredictHeld): the leader's as observed
/// over its last two samples (exact: u0 is held over each period); a neighbour's estimate with
/// `own`, the leader's acceleration as the follower's own observer shows it
/// (realtime::OwnAcceleration), clamped to the leader's input bound |a| <= u0max (the
/// estimates converge to the leader's state, whose acceleration is that bounded).
/// Not the neighbour's own observed acceleration: inside a loop it makes the predictor
/// v^k + (v^k - v^{k-1}) = 2 v^k - v^{k-1}, which is unstable when inputs stay late: with
/// every input one period late it diverges within 0.11 s at 1 kHz and 500 Hz on the paper's
/// example and on the N = 5, 10, 20 rings (docs/sampled-data.md: z^2 = mu (2z - 1) has a
/// root outside the unit circle for an eigenvalue mu < -1/3 of D^-1 A). Clamped, it is
/// bounded, but it carries the chattering of the neighbour's estimate. Core tests
/// `LateInputs.*` run the cases.
inline double LateAcceleration(LateInput kind, double observed, double own, double u0max) {
  if (kind == LateInput::kLeader) return observed;
  return std::clamp(own, -u0max, u0max);
}

/// The follower's own plant sample of period `from` carried to period `to` (>= from) with the
/// controls it applied itself, u[0] = u(from), ..., u[to - from - 1] = u(to - 1), and the
/// plant's sub-steps: what the plant computes when those controls arrived in time, except the
/// disturbance, which the follower does not know. The error is the disturbance's effect alone
/// (at most h delta_i per period in velocity), not fed back through the loop as the observed
/// acceleration would be. Tested against PlantAdvance.
PlantState CarryOwnPlant(PlantState x, const double* u, long long from, long long to, double h, int substeps);

/// The leader's plant state carried from period `from` to period `to` (>= from) under its own
/// input u0(t_m) held over each period m, with the plant's sub-steps: exactly what the plant
/// computes for agent 0 when each u0 arrived in time (the leader has no disturbance). A
/// real-time leader uses it when the plant's sample of the current period came late.
PlantState AdvanceLeader(const Scenario& s, PlantState x0, long long from, long long to);

/// Leader input u0(t_k) (held over the period like every other input).
inline double LeaderInput(const Scenario& s, double t) {
  return Evaluate(s.leader.input, t);
}

}  // namespace ftc
