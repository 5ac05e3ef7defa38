#include "ftc/simulator.h"

#include <vector>

#include "ftc/agent.h"

namespace ftc {

SimulationResult Simulate(const Scenario& s, const Design& d, const GraphModel& g, StepSink& sink,
                          const std::function<bool()>& should_stop) {
  const int n = g.n;
  const double h = s.Period();
  const int substeps = s.SubSteps();
  const long long steps = s.Steps();
  // One plan per follower: the configuration of each phase of the graph's schedule (one phase
  // without a schedule), in force from its first period on.
  std::vector<FollowerPlan> plans;
  plans.reserve(n);
  const std::vector<GraphModel> models = ScheduleModels(s, g);
  for (int i = 1; i <= n; ++i) plans.push_back(MakeFollowerPlan(s, d, models, i));
  std::vector<double> x(n), v(n), xh(n), vh(n), u(n), xh_next(n), vh_next(n);
  for (int i = 0; i < n; ++i) {
    x[i] = s.followers[i].x0;
    v[i] = s.followers[i].v0;
    xh[i] = s.followers[i].xhat0;
    vh[i] = s.followers[i].vhat0;
  }
  PlantState leader{s.leader.x0, s.leader.v0};
  std::vector<NeighbourEstimate> nb;
  SimulationResult result;
  for (long long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * h;
    const double u0 = LeaderInput(s, t);
    for (int i = 0; i < n; ++i) {
      const FollowerConfig& c = plans[i].At(k);
      nb.clear();
      for (const Neighbour& m : c.neighbours) nb.push_back({m.weight, xh[m.j - 1], vh[m.j - 1]});
      FollowerInput in;
      in.plant = {x[i], v[i]};
      in.own = {xh[i], vh[i]};
      in.neighbours = nb.data();
      in.neighbour_count = nb.size();
      in.leader = leader;
      const FollowerOutput out = FollowerStep(c, in, t, h);
      xh_next[i] = out.next.xhat;
      vh_next[i] = out.next.vhat;
      u[i] = out.u;
    }
    StepRecord r{k, t, leader.x, leader.v, u0, n, x.data(), v.data(), xh.data(), vh.data(), u.data()};
    if (auto why = FindDivergence(r)) {
      result.stop_reason = *why;
      return result;
    }
    sink.OnStep(r);
    ++result.periods;
    if (k == steps) break;
    if (should_stop && (k & 1023) == 0 && should_stop()) {
      result.stop_reason = "stopped by signal at t = " + std::to_string(t) + " s";
      return result;
    }
    leader = PlantAdvance(leader, u0, nullptr, t, h, substeps);
    for (int i = 0; i < n; ++i) {
      const PlantState p = PlantAdvance({x[i], v[i]}, u[i], &s.followers[i].disturbance, t, h, substeps);
      x[i] = p.x;
      v[i] = p.v;
    }
    xh.swap(xh_next);
    vh.swap(vh_next);
  }
  result.completed = true;
  return result;
}

}  // namespace ftc
