#include "ftc/design.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ftc/agent.h"
#include "ftc/gamma.h"

namespace ftc {

GainSample GainSchedule::At(double t) const {
  GainSample s;
  if (!time_varying) return s;
  s.rho1 = g1.Value(t);
  s.rho2 = g2.Value(t);
  s.rho3 = g3.Value(t);
  s.rho3_dot = g3.Derivative(t);
  return s;
}

bool Design::AllConditionsHold() const {
  for (const auto& c : conditions) {
    if (!c.holds) return false;
  }
  return true;
}

std::vector<Condition> ObserverGainConditions(const Scenario& s, const Design& d, int n, double lambda) {
  constexpr double kNever = std::numeric_limits<double>::infinity();  // no gain is enough
  const double scale = static_cast<double>(n) * d.gamma_rho;
  const double x_min = lambda > 0.0 ? scale / (lambda * s.observer.deadline_position) : kNever;
  const double v_min = lambda > 0.0 ? scale / (lambda * s.observer.deadline_velocity) : kNever;
  // The relative margin forgives the rounding of gains computed as exactly these minima.
  return {{"kappa_x >= N gamma(rho) / (lambda_min T_c2)", "Theorem 3", d.observer.kappa_x, x_min,
           d.observer.kappa_x >= x_min * (1.0 - 1e-12)},
          {"kappa_v >= N gamma(rho) / (lambda_min T_c1)", "Theorem 3", d.observer.kappa_v, v_min,
           d.observer.kappa_v >= v_min * (1.0 - 1e-12)}};
}

namespace {

/// The bounds of a switching schedule (graph.h). The paper proves nothing for switching graphs;
/// what carries over is this. After the last switch, at t_s, the graph is fixed, and the state
/// at t_s is just an initial condition: Theorem 3's observer bounds are uniform in the initial
/// condition, and its gain conditions hold on that graph (the gains use the smallest lambda),
/// so the estimates are exact by t_s + T_c1 (velocity) and t_s + T_c1 + T_c2 (position). From
/// then on Theorem 4's sliding-mode controller runs on exact estimates, so the tracking error
/// settles within That_c2 + sqrt(2) That_c1 (paper: That_c1 + That_c2) of
/// max(T'_o, t_s + T_c1 + T_c2). Nothing is claimed before t_s. Theorem 5's time-varying
/// gains are tied to windows that start at t0 and T'_o, not at t_s: the non-autonomous protocol
/// keeps no guarantee under switching.
void SwitchedBounds(const Scenario& s, Design* d) {
  const double h = s.Period();
  const double ts = static_cast<double>(SwitchPeriod(s.graph.schedule.back().from, h)) * h;
  d->last_switch = ts;
  if (s.protocol == Protocol::kNonAutonomous) {
    if (d->not_guaranteed.empty())
      d->not_guaranteed =
          "the graph switches (graph.schedule) and the protocol is non-autonomous: Theorem 5's time-varying gains "
          "run on windows fixed from t0, so no bound is guaranteed after a switch (docs/switching.md)";
    return;
  }
  const ObserverSpec& o = s.observer;
  const ControllerSpec& c = s.controller;
  const double observed = ts + o.deadline_velocity + o.deadline_position;
  const double from = std::max(c.start, observed);
  d->bound = {ts + o.deadline_velocity, observed, from + c.that_c2 + std::sqrt(2.0) * c.that_c1};
  d->bound_paper = {ts + o.deadline_velocity, observed, from + c.that_c1 + c.that_c2};
}

}  // namespace

Design ComputeDesign(const Scenario& s, const GraphModel& g) {
  Design d;
  d.n = g.n;
  d.directed = g.directed;
  // Switching (graph.schedule): the gains are designed on the smallest lambda over the phases,
  // so that Theorem 3's gain conditions hold on every graph the run meets.
  double lambda = g.lambda_min;
  if (!s.graph.schedule.empty()) {
    for (const GraphModel& m : BuildScheduleModels(s.graph)) {
      lambda = std::min(lambda, m.lambda_min);
      d.phase_lambda.push_back(m.lambda_min);
      const std::size_t p = d.phase_first_period.size();
      d.phase_first_period.push_back(p == 0 ? 0 : SwitchPeriod(s.graph.schedule[p - 1].from, s.Period()));
    }
  }
  d.lambda_min = lambda;
  d.gamma_rho = GammaRho(s.observer.rho);
  d.gamma1 = Gamma1(s.controller.alpha1, s.controller.beta1);
  d.gamma2 = Gamma2(s.controller.rho2);
  d.u0max = s.leader.u_max.value_or(SupAbs(s.leader.input));
  for (const auto& f : s.followers) d.delta.push_back(f.delta.value_or(SupAbs(f.disturbance)));

  const double n = static_cast<double>(g.n);
  d.kappa_v_min = n * d.gamma_rho / (lambda * s.observer.deadline_velocity);
  d.kappa_x_min = n * d.gamma_rho / (lambda * s.observer.deadline_position);
  d.gains_from_theorem = !s.observer.kappa_x && !s.observer.kappa_v && !s.observer.zeta_v;
  d.observer.psi = Psi(s.observer.rho);
  d.observer.kappa_x = s.observer.kappa_x.value_or(d.kappa_x_min);
  d.observer.kappa_v = s.observer.kappa_v.value_or(d.kappa_v_min);
  d.observer.zeta_x = s.observer.zeta_x;
  d.observer.zeta_v = s.observer.zeta_v.value_or(d.u0max / d.observer.kappa_v);

  const ObserverSpec& o = s.observer;
  const ControllerSpec& c = s.controller;
  auto add = [&](std::string name, std::string theorem, double lhs, double rhs, bool holds) {
    d.conditions.push_back({std::move(name), std::move(theorem), lhs, rhs, holds});
  };
  const std::string th_o = "Theorem 3";
  const std::string th_c = "Theorem 4";
  add("observer k p < 1", th_o, o.rho.k * o.rho.p, 1.0, o.rho.k * o.rho.p < 1.0);
  add("observer k q > 1", th_o, o.rho.k * o.rho.q, 1.0, o.rho.k * o.rho.q > 1.0);
  add("zeta_x >= 0", th_o, o.zeta_x, 0.0, o.zeta_x >= 0.0);
  for (Condition& gain : ObserverGainConditions(s, d, g.n, lambda)) d.conditions.push_back(std::move(gain));
  add("kappa_v zeta_v >= u0max", th_o, d.observer.kappa_v * d.observer.zeta_v, d.u0max,
      d.observer.kappa_v * d.observer.zeta_v >= d.u0max * (1.0 - 1e-12));
  if (g.directed) {
    // Theorem 3's proof needs a symmetric M; a directed graph's is not (graph.h). The gains
    // above used lambda_P in place of lambda_min(M): a heuristic, so the bounds are targets.
    d.not_guaranteed =
        "the graph is directed: Theorems 3 (Section 4.1) and 5 (Section 5) need M = Q + B symmetric, so no bound is "
        "guaranteed; the "
        "observer gains use lambda_P = lambda_min(PM + M'P) / (2 lambda_max P) in place of lambda_min(M), a "
        "heuristic (docs/directed-graphs.md)";
    add("M symmetric (undirected graph)", "Theorem 3", 0.0, 0.0, false);
    add("lambda_P > 0 (directed: P M + M'P positive definite)", "heuristic, graph.h", lambda, 0.0, lambda > 0.0);
  } else {
    add("lambda_min(M) > 0 (M positive definite)", "lemma in section 2.1", lambda, 0.0, lambda > 0.0);
  }
  add("controller k' p' < 1", th_c, c.rho2.k * c.rho2.p, 1.0, c.rho2.k * c.rho2.p < 1.0);
  add("controller k' q' > 1", th_c, c.rho2.k * c.rho2.q, 1.0, c.rho2.k * c.rho2.q > 1.0);
  add("leader |u0(t)| <= u0max", "problem statement", SupAbs(s.leader.input), d.u0max,
      SupAbs(s.leader.input) <= d.u0max * (1.0 + 1e-12));
  for (int i = 0; i < g.n; ++i) {
    const double zeta_i = c.zeta.value_or(d.u0max + d.delta[i]);
    d.controller.push_back(MakeControllerGains(c.alpha1, c.beta1, c.rho2, c.that_c1, c.that_c2, zeta_i));
    const std::string idx = std::to_string(i + 1);
    add("zeta_" + idx + " >= u0max + delta_" + idx, th_c, zeta_i, d.u0max + d.delta[i],
        zeta_i >= (d.u0max + d.delta[i]) * (1.0 - 1e-12));
    const double sup_d = SupAbs(s.followers[i].disturbance);
    add("follower " + idx + " |Delta(t)| <= delta_" + idx, "problem statement", sup_d, d.delta[i],
        sup_d <= d.delta[i] * (1.0 + 1e-12));
  }

  const double root2 = std::sqrt(2.0);
  const double t_start = c.start;
  if (s.protocol == Protocol::kAutonomous) {
    d.bound_paper = {o.deadline_velocity, o.deadline_velocity + o.deadline_position, t_start + c.that_c1 + c.that_c2};
    d.bound = {o.deadline_velocity, o.deadline_velocity + o.deadline_position, t_start + c.that_c2 + root2 * c.that_c1};
  } else {
    const NonAutonomousSpec& na = s.non_autonomous;
    d.schedule.time_varying = true;
    d.schedule.g1 = {na.alpha_hat[0], na.horizon[0], o.deadline_velocity, na.t0};
    d.schedule.g2 = {na.alpha_hat[1], na.horizon[1], o.deadline_position,
                     na.t0 + d.schedule.g1.Eta() * o.deadline_velocity};
    const double tc3 = na.tc3.value_or(c.that_c1 + c.that_c2);
    d.schedule.g3 = {na.alpha_hat[2], na.horizon[2], tc3, t_start};
    const double eta1 = d.schedule.g1.Eta();
    const double eta2 = d.schedule.g2.Eta();
    const double eta3 = d.schedule.g3.Eta();
    d.bound_paper = {na.t0 + eta1 * o.deadline_velocity,
                     na.t0 + eta1 * o.deadline_velocity + eta2 * o.deadline_position, t_start + eta3 * tc3};
    d.bound = d.bound_paper;
    d.bound.tracking = t_start + eta3 * (c.that_c2 + root2 * c.that_c1);
    add("T_c3 > 0", "Theorem 5", tc3, 0.0, tc3 > 0.0);
    // The step Theorem 5's proof leaves out: in tau = integral of rho_1 dt the observer is
    // Theorem 3's, which settles by tau = T_c1; the window [t0, t0 + eta_1 T_c1) maps onto
    // tau < TauCovered(), so t0 + eta_1 T_c1 bounds the settling only if TauCovered() >= T_c1
    // (and likewise rho_2, T_c2). docs/paper-notes.md, "Theorem 5, corrected".
    add("rho_1 window covers T_c1 in tau-time", "Theorem 5 (corrected)", d.schedule.g1.TauCovered(),
        o.deadline_velocity, d.schedule.g1.TauCovered() >= o.deadline_velocity * (1.0 - 1e-9));
    add("rho_2 window covers T_c2 in tau-time", "Theorem 5 (corrected)", d.schedule.g2.TauCovered(),
        o.deadline_position, d.schedule.g2.TauCovered() >= o.deadline_position * (1.0 - 1e-9));
  }
  if (!s.graph.schedule.empty()) SwitchedBounds(s, &d);
  return d;
}

}  // namespace ftc
