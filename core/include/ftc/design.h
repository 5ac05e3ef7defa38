#pragma once
// Gain design from the user's deadlines and the theorems' conditions.
//
// Theorem 3 (observer), with N followers, lambda = lambda_min(M):
//   kappa_v >= N gamma(rho) / (lambda T_c1),   kappa_x >= N gamma(rho) / (lambda T_c2),
//   kappa_v zeta_v >= u0max,   zeta_x >= 0,   kp < 1 < kq
// => the observer error is zero before T_o = T_c1 + T_c2 (velocity before T_c1).
//
// Theorem 4 (controller):
//   zeta_i >= u0max + delta_i,  k'p' < 1 < k'q'
// => tracking before T'_o + That_c1 + That_c2 as stated; the bound the construction
//    delivers is T'_o + That_c2 + sqrt(2) That_c1 (docs/paper-notes.md item 5).
//
// Theorem 5 (time-varying gains, eta_i = 1 - exp(-alpha_hat_i T_i)):
//   velocity before t0 + eta_1 T_c1, position before T_o = t0 + eta_1 T_c1 + eta_2 T_c2,
//   tracking before T'_o + eta_3 T_c3 (paper, T_c3 = That_c1 + That_c2) or
//   T'_o + eta_3 (That_c2 + sqrt(2) That_c1) (corrected, docs/paper-notes.md item 6).

#include <optional>
#include <string>
#include <vector>

#include "ftc/controller.h"
#include "ftc/graph.h"
#include "ftc/observer.h"
#include "ftc/scenario.h"
#include "ftc/time_varying_gain.h"

namespace ftc {

/// rho1, rho2, rho3 of Theorem 5 as functions of t; all 1 when autonomous.
struct GainSchedule {
  bool time_varying = false;
  TimeVaryingGain g1;  ///< rho1 = kappa_hat_1(t; t0, T_c1, T_alpha)
  TimeVaryingGain g2;  ///< rho2 = kappa_hat_2(t; t0 + eta_1 T_c1, T_c2, T_beta)
  TimeVaryingGain g3;  ///< rho3 = kappa_hat_3(t; T'_o, T_c3, T_gamma)
  [[nodiscard]] GainSample At(double t) const;
};

/// One theorem condition, evaluated.
struct Condition {
  std::string name;     ///< e.g. "kappa_v >= N gamma / (lambda_min T_c1)"
  std::string theorem;  ///< label in the paper
  double lhs = 0.0;
  double rhs = 0.0;
  bool holds = false;
};

struct SettlingBounds {
  double observer_velocity = 0.0;
  double observer_position = 0.0;
  double tracking = 0.0;
};

struct Design {
  int n = 0;
  bool directed = false;    ///< the graph's edges are one-way (graph.h)
  double lambda_min = 0.0;  ///< lambda_min(M), or lambda_P when directed
  double gamma_rho = 0.0;
  double gamma1 = 0.0;
  double gamma2 = 0.0;
  double u0max = 0.0;         ///< declared (or derived) leader input bound
  std::vector<double> delta;  ///< declared (or derived) disturbance bounds, index i-1
  double kappa_x_min = 0.0;   ///< the theorem's lower bounds
  double kappa_v_min = 0.0;
  bool gains_from_theorem = true;  ///< false when kappa_x, kappa_v or zeta_v was given
  ObserverGains observer;
  std::vector<ControllerGains> controller;  ///< per follower (zeta_i differs), index i-1
  GainSchedule schedule;
  std::vector<Condition> conditions;
  SettlingBounds bound;        ///< what the math delivers (reported and checked)
  SettlingBounds bound_paper;  ///< as the paper's theorems state them
  /// Why no theorem covers this scenario, so that its bounds are targets, not guarantees, and a
  /// run's bounds_met is null (empty: the paper's theorems apply, given their conditions).
  /// Set for directed graphs (graph.h): the gains come from lambda_P.
  std::string not_guaranteed;
  /// The time of the last graph switch (graph.schedule), from which the bounds are counted
  /// (design.cc, SwitchedBounds); nullopt without a schedule.
  std::optional<double> last_switch;
  /// Per phase of the schedule (phase 0 first): lambda_min(M) (lambda_P when directed), and
  /// the period it takes over; empty without a schedule.
  std::vector<double> phase_lambda;
  std::vector<long long> phase_first_period;
  [[nodiscard]] bool AllConditionsHold() const;
};

/// Computes gains, conditions and bounds for the scenario's protocol. Pure.
Design ComputeDesign(const Scenario& s, const GraphModel& g);

/// Theorem 3's two gain conditions, kappa_x >= n gamma(rho) / (lambda T_c2) and
/// kappa_v >= n gamma(rho) / (lambda T_c1), for the observer gains of `d` on a graph of `n`
/// followers with lambda_min(M) = `lambda`: on the scenario's graph (ComputeDesign), or on what
/// remains of it when followers leave a run, where they say whether the observer's fixed-time
/// guarantee still holds for the others. lambda <= 0 (a follower cut off) fails both.
std::vector<Condition> ObserverGainConditions(const Scenario& s, const Design& d, int n, double lambda);

}  // namespace ftc
