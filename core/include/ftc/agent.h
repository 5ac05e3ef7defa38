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
};

FollowerConfig MakeFollowerConfig(const Scenario& s, const Design& d, const GraphModel& g, int i);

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
/// (docs/discretization.md). Equal, bit for bit, to FollowerObserve then FollowerControl.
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
