#include "ftc/simulator.h"

#include <vector>

#include "ftc/agent.h"

namespace ftc {

namespace {

/// One scalar problem (one axis) of the in-process loop, one period at a time.
class AxisLoop {
 public:
  AxisLoop(const Scenario& s, const Design& d, const GraphModel& g)
      : s_(s), n_(g.n), h_(s.Period()), substeps_(s.SubSteps()) {
    // One plan per follower: the configuration of each phase of the graph's schedule (one
    // phase without a schedule), in force from its first period on.
    plans_.reserve(static_cast<std::size_t>(n_));
    const std::vector<GraphModel> models = ScheduleModels(s, g);
    for (int i = 1; i <= n_; ++i) plans_.push_back(MakeFollowerPlan(s, d, models, i));
    for (auto* a : {&x_, &v_, &xh_, &vh_, &u_, &xh_next_, &vh_next_}) a->resize(static_cast<std::size_t>(n_));
    for (int i = 0; i < n_; ++i) {
      x_[i] = s.followers[i].x0;
      v_[i] = s.followers[i].v0;
      xh_[i] = s.followers[i].xhat0;
      vh_[i] = s.followers[i].vhat0;
    }
    leader_ = {s.leader.x0, s.leader.v0};
  }

  /// Period k: every follower steps from period-k values (Jacobi across agents); the record
  /// holds the state at t_k and u^k.
  StepRecord Step(long long k) {
    const double t = static_cast<double>(k) * h_;
    u0_ = LeaderInput(s_, t);
    for (int i = 0; i < n_; ++i) {
      const FollowerConfig& c = plans_[i].At(k);
      nb_.clear();
      for (const Neighbour& m : c.neighbours) nb_.push_back({m.weight, xh_[m.j - 1], vh_[m.j - 1]});
      FollowerInput in;
      in.plant = {x_[i], v_[i]};
      in.own = {xh_[i], vh_[i]};
      in.neighbours = nb_.data();
      in.neighbour_count = nb_.size();
      in.leader = leader_;
      const FollowerOutput out = FollowerStep(c, in, t, h_);
      xh_next_[i] = out.next.xhat;
      vh_next_[i] = out.next.vhat;
      u_[i] = out.u;
    }
    return {k, t, leader_.x, leader_.v, u0_, n_, x_.data(), v_.data(), xh_.data(), vh_.data(), u_.data()};
  }

  /// The plant over [t_k, t_{k+1}) under the inputs of Step(k).
  void Advance(long long k) {
    const double t = static_cast<double>(k) * h_;
    leader_ = PlantAdvance(leader_, u0_, nullptr, t, h_, substeps_);
    for (int i = 0; i < n_; ++i) {
      const PlantState p = PlantAdvance({x_[i], v_[i]}, u_[i], &s_.followers[i].disturbance, t, h_, substeps_);
      x_[i] = p.x;
      v_[i] = p.v;
    }
    xh_.swap(xh_next_);
    vh_.swap(vh_next_);
  }

 private:
  const Scenario& s_;
  int n_;
  double h_;
  int substeps_;
  std::vector<FollowerPlan> plans_;
  std::vector<double> x_, v_, xh_, vh_, u_, xh_next_, vh_next_;
  std::vector<NeighbourEstimate> nb_;
  PlantState leader_;
  double u0_ = 0.0;
};

/// The period loop over d axes, each its own AxisLoop: deliver(records) per period.
template <typename Deliver>
SimulationResult Run(const std::vector<Scenario>& axes, const std::vector<Design>& designs, const GraphModel& g,
                     const Deliver& deliver, const std::function<bool()>& should_stop) {
  std::vector<AxisLoop> loops;
  loops.reserve(axes.size());
  for (std::size_t a = 0; a < axes.size(); ++a) loops.emplace_back(axes[a], designs[a], g);
  std::vector<StepRecord> records(axes.size());
  const long long steps = axes.front().Steps();
  SimulationResult result;
  for (long long k = 0; k <= steps; ++k) {
    for (std::size_t a = 0; a < loops.size(); ++a) {
      records[a] = loops[a].Step(k);
      if (auto why = FindDivergence(records[a])) {
        result.stop_reason = *why + (axes.size() > 1 ? " (axis " + std::to_string(a + 1) + ")" : "");
        return result;
      }
    }
    deliver(records);
    ++result.periods;
    if (k == steps) break;
    if (should_stop && (k & 1023) == 0 && should_stop()) {
      result.stop_reason = "stopped by signal at t = " + std::to_string(records[0].t) + " s";
      return result;
    }
    for (std::size_t a = 0; a < loops.size(); ++a) loops[a].Advance(k);
  }
  result.completed = true;
  return result;
}

}  // namespace

SimulationResult Simulate(const Scenario& s, const Design& d, const GraphModel& g, StepSink& sink,
                          const std::function<bool()>& should_stop) {
  return Run(
      {s}, {d}, g, [&sink](const std::vector<StepRecord>& r) { sink.OnStep(r[0]); }, should_stop);
}

SimulationResult SimulateAxes(const Scenario& s, const std::vector<Design>& designs, const GraphModel& g,
                              AxesSink& sink, const std::function<bool()>& should_stop) {
  std::vector<Scenario> axes;
  axes.reserve(static_cast<std::size_t>(s.dimension()));
  for (int a = 0; a < s.dimension(); ++a) axes.push_back(AxisScenario(s, a));
  return Run(
      axes, designs, g, [&sink](const std::vector<StepRecord>& r) { sink.OnStep(r); }, should_stop);
}

std::vector<Design> ComputeAxisDesigns(const Scenario& s, const GraphModel& g) {
  std::vector<Design> d;
  d.reserve(static_cast<std::size_t>(s.dimension()));
  for (int a = 0; a < s.dimension(); ++a) d.push_back(ComputeDesign(AxisScenario(s, a), g));
  return d;
}

}  // namespace ftc
