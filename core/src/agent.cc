#include "ftc/agent.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace ftc {

FollowerConfig MakeFollowerConfig(const Scenario& s, const Design& d, const GraphModel& g, int i) {
  FollowerConfig c;
  c.index = i;
  c.observer = d.observer;
  c.controller = d.controller[i - 1];
  c.schedule = d.schedule;
  c.b = g.b[i - 1];
  c.neighbours = g.neighbours[i - 1];
  c.scheme = s.simulation.scheme;
  c.controller_start = s.controller.start;
  c.u0max = d.u0max;
  c.offset = s.followers[static_cast<std::size_t>(i - 1)].offset;
  return c;
}

long long SwitchPeriod(double from, double h) {
  return static_cast<long long>(std::ceil(from / h - 1e-9));
}

std::vector<GraphModel> ScheduleModels(const Scenario& s, const GraphModel& g) {
  if (s.graph.schedule.empty()) return {g};
  return BuildScheduleModels(s.graph);
}

FollowerPlan MakeFollowerPlan(const Scenario& s, const Design& d, int i) {
  return MakeFollowerPlan(s, d, BuildScheduleModels(s.graph), i);
}

FollowerPlan MakeFollowerPlan(const Scenario& s, const Design& d, const std::vector<GraphModel>& models, int i) {
  std::vector<int> all;  // the union of i's neighbours over the phases, ascending
  for (const GraphModel& g : models)
    for (const Neighbour& m : g.neighbours[static_cast<std::size_t>(i - 1)]) all.push_back(m.j);
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  FollowerPlan plan;
  for (std::size_t p = 0; p < models.size(); ++p) {
    FollowerConfig c = MakeFollowerConfig(s, d, models[p], i);
    c.neighbours.clear();
    for (int j : all) c.neighbours.push_back({j, models[p].adjacency(i - 1, j - 1)});
    plan.phases.push_back(std::move(c));
    plan.first_period.push_back(p == 0 ? 0 : SwitchPeriod(s.graph.schedule[p - 1].from, s.Period()));
  }
  return plan;
}

int ListenersOverSchedule(const std::vector<GraphModel>& models, int j) {
  std::set<int> who;
  for (const GraphModel& m : models)
    for (const Neighbour& l : m.listeners[static_cast<std::size_t>(j - 1)]) who.insert(l.j);
  return static_cast<int>(who.size());
}

int LeaderLinksOverSchedule(const Graph& g) {
  int linked = 0;
  for (int i = 0; i < g.n; ++i) {
    bool any = g.leader_links[static_cast<std::size_t>(i)] > 0.0;
    for (const GraphPhase& p : g.schedule) any = any || p.leader_links[static_cast<std::size_t>(i)] > 0.0;
    linked += any ? 1 : 0;
  }
  return linked;
}

LeaderEstimate FollowerObserve(const FollowerConfig& c, const FollowerInput& in, double t, double h) {
  const GainSample rho = c.schedule.At(t);
  const LocalSums sums = ComputeLocalSums(in.neighbours, in.neighbour_count, c.b, in.leader.x, in.leader.v);
  if (c.scheme == Scheme::kEuler) return ObserverStepEuler(c.observer, sums, in.own, rho.rho1, rho.rho2, h);
  return ObserverStepImplicit(c.observer, sums, in.own, rho.rho1, rho.rho2, h);
}

double FollowerControl(const FollowerConfig& c, const FollowerInput& in, const LeaderEstimate& next, double t,
                       double h) {
  if (t < c.controller_start) return 0.0;
  const GainSample rho = c.schedule.At(t);
  // Formation (docs/formations.md): the paper's errors of Section 4 with x_i - d_i for x_i.
  const double xi = in.plant.x - c.offset;
  const double ex = xi - in.own.xhat;
  const double ev = in.plant.v - in.own.vhat;
  if (c.scheme == Scheme::kEuler) return ControlLaw(c.controller, ex, ev, rho.rho3, rho.rho3_dot);
  // C-ff: predicted errors at u = 0 against the observer's new estimate.
  const double px = xi + h * in.plant.v - next.xhat;
  const double pv = in.plant.v - next.vhat;
  return ControlImplicit(c.controller, px, pv, ex, ev, rho.rho3, rho.rho3_dot, h);
}

FollowerOutput FollowerStep(const FollowerConfig& c, const FollowerInput& in, double t, double h) {
  FollowerOutput out;
  out.next = FollowerObserve(c, in, t, h);
  out.u = FollowerControl(c, in, out.next, t, h);
  return out;
}

PlantState PlantAdvance(PlantState s, double u, const Signal* disturbance, double t, double h, int substeps) {
  const double dt = h / substeps;
  for (int m = 0; m < substeps; ++m) {
    const double tau = t + m * dt;
    const double delta = disturbance != nullptr ? Evaluate(*disturbance, tau) : 0.0;
    const double x_next = s.x + dt * s.v;
    s.v = s.v + dt * (u + delta);
    s.x = x_next;
  }
  return s;
}

PlantState AdvanceLeader(const Scenario& s, PlantState x0, long long from, long long to) {
  const double h = s.Period();
  for (long long m = from; m < to; ++m) {
    const double t = static_cast<double>(m) * h;
    x0 = PlantAdvance(x0, LeaderInput(s, t), nullptr, t, h, s.SubSteps());
  }
  return x0;
}

PlantState CarryOwnPlant(PlantState x, const double* u, long long from, long long to, double h, int substeps) {
  for (long long m = from; m < to; ++m) {
    x = PlantAdvance(x, u[m - from], nullptr, static_cast<double>(m) * h, h, substeps);
  }
  return x;
}

}  // namespace ftc
