// Real-time loops (ftc run --mode realtime). Every process wakes on absolute deadlines of a
// monotonic clock from the common start time t0 (phases: plant 0, leader h/4, followers h/2),
// uses the newest sample it has of each input (held when nothing new came: zero-order hold),
// and records loop statistics. With every sample on time this is the sampled-data semantics of
// `ftc simulate` with period h (docs/processes.md).
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>

#include "ftc/dds/nodes.h"
#include "ftc/metrics.h"

namespace ftc::bus {

namespace {

double NowMinusUs(std::int64_t source_ns) { return static_cast<double>(WallClockNs() - source_ns) * 1e-3; }

void WriteStats(const NodeRuntime& rt, const LoopStats& stats, double rate_hz) {
  std::ofstream out(rt.options().run_dir + "/records/" + rt.name() + ".loop.json");
  out << stats.ToJson(rate_hz).dump(2) << "\n";
}

/// Ends a loop: writes the statistics, reports the final state, returns the exit code.
int EndLoop(NodeRuntime& rt, const LoopStats& stats, double h, AgentState state, long long k, const std::string& message) {
  WriteStats(rt, stats, 1.0 / h);
  if (state == AgentState::kStopped) {
    rt.Report(state, k - 1, "stopped at period " + std::to_string(k));
    return kExitStopped;
  }
  rt.Finish(state, k, message);
  return state == AgentState::kDone ? kExitDone : kExitFailed;
}

/// Accounts one held input for period k: stale when not of period k or older than the limit.
template <typename T>
void Account(LoopStats& stats, const std::string& name, const Held<T>& held, long long k, double stale_us) {
  if (!held.valid) {
    stats.Input(name, 0.0, true, true);
    return;
  }
  const double age = NowMinusUs(held.source_ns);
  stats.Input(name, age, held.sample.step() < k || age > stale_us, false);
}

}  // namespace

int FollowerNode::RunRealtime() {
  const double h = scenario_.Period();
  const long long steps = scenario_.Steps();
  const int i = config_.index;
  const double stale_us = rt_->options().stale_after_s * 1e6;
  LoopStats stats;
  stats.SetNote(RequestRealtimePriority(rt_->options().realtime_priority));
  PeriodicClock clock(t0_ns_, h, 0.5);
  LeaderEstimate own{scenario_.followers[static_cast<std::size_t>(i - 1)].xhat0,
                     scenario_.followers[static_cast<std::size_t>(i - 1)].vhat0};
  Held<ftc_msgs::PlantState> plant;
  Held<ftc_msgs::LeaderState> leader;
  std::vector<Held<ftc_msgs::Estimate>> est(est_in_.size());
  std::vector<NeighbourEstimate> nb;
  std::string why;
  const auto period_us = h * 1e6;
  for (long long k = 0; k <= steps; ++k) {
    const double late = clock.SleepUntil(k);
    if (rt_->StopRequested()) return EndLoop(*rt_, stats, h, AgentState::kStopped, k, "");
    {
      auto lock = rt_->bus().Lock();
      Held<ftc_msgs::PlantState> p;
      if (TakeLatest(*plant_in_, &p.sample, &p.source_ns) && !Check(p.sample, i)) plant = {p.sample, p.source_ns, true};
      if (leader_in_) {
        Held<ftc_msgs::LeaderState> l;
        if (TakeLatest(*leader_in_, &l.sample, &l.source_ns) && !Check(l.sample)) leader = {l.sample, l.source_ns, true};
      }
      for (std::size_t n = 0; n < est_in_.size(); ++n) {
        Held<ftc_msgs::Estimate> e;
        if (TakeLatest(*est_in_[n], &e.sample, &e.source_ns) && !Check(e.sample, config_.neighbours[n].j))
          est[n] = {e.sample, e.source_ns, true};
      }
    }
    Account(stats, PlantTopic(i), plant, k, stale_us);
    if (leader_in_) Account(stats, kLeaderTopic, leader, k, stale_us);
    nb.clear();
    for (std::size_t n = 0; n < est.size(); ++n) {
      Account(stats, EstimateTopic(config_.neighbours[n].j), est[n], k, stale_us);
      // A neighbour never heard from is left out of the sums; a late one is held.
      if (est[n].valid) nb.push_back({config_.neighbours[n].weight, est[n].sample.xhat(), est[n].sample.vhat()});
    }
    FollowerInput in;
    in.own = own;
    in.neighbours = nb.data();
    in.neighbour_count = nb.size();
    if (leader_in_ && leader.valid) in.leader = FromMsg(leader.sample);
    FollowerConfig cfg = config_;
    if (leader_in_ && !leader.valid) cfg.b = 0.0;
    const double t = static_cast<double>(k) * h;
    const LeaderEstimate next = FollowerObserve(cfg, in, t, h);
    double u = 0.0;
    if (plant.valid) {
      in.plant = FromMsg(plant.sample);
      u = FollowerControl(cfg, in, next, t, h);
    }
    const double rec[kFollowerFields] = {in.plant.x, in.plant.v, own.xhat, own.vhat, u};
    record_->Append(k, rec);
    for (double v : {u, next.xhat, next.vhat}) {
      if (!std::isfinite(v) || std::fabs(v) > kDivergenceLimit) {
        return EndLoop(*rt_, stats, h, AgentState::kFailed, k,
                       "diverged at t = " + std::to_string(t) + " s (period " + std::to_string(k) + ")");
      }
    }
    const std::int64_t stamp = WallClockNs();
    if (k < steps) {
      if (!est_out_->Write(ToMsg(i, k + 1, next, stamp), &why) || !control_out_->Write(ToControlMsg(i, k, u, stamp), &why))
        spdlog::warn("follower {}: period {}: {}", i, k, why);
    }
    const double done = clock.SinceDeadlineUs(k);
    stats.Period(late, done - late, done > period_us);
    own = next;
    rt_->Progress(k);
  }
  return EndLoop(*rt_, stats, h, AgentState::kDone, steps, "");
}

int LeaderNode::RunRealtime() {
  const double h = scenario_.Period();
  const long long steps = scenario_.Steps();
  const double stale_us = rt_->options().stale_after_s * 1e6;
  LoopStats stats;
  stats.SetNote(RequestRealtimePriority(rt_->options().realtime_priority));
  PeriodicClock clock(t0_ns_, h, 0.25);
  Held<ftc_msgs::PlantState> plant;
  plant.sample = ToMsg(0, 0, PlantState{scenario_.leader.x0, scenario_.leader.v0}, 0);
  std::string why;
  const auto period_us = h * 1e6;
  for (long long k = 0; k <= steps; ++k) {
    const double late = clock.SleepUntil(k);
    if (rt_->StopRequested()) return EndLoop(*rt_, stats, h, AgentState::kStopped, k, "");
    {
      auto lock = rt_->bus().Lock();
      Held<ftc_msgs::PlantState> p;
      if (TakeLatest(*plant_in_, &p.sample, &p.source_ns) && !Check(p.sample, 0)) plant = {p.sample, p.source_ns, true};
    }
    Account(stats, PlantTopic(0), plant, k, stale_us);
    const PlantState x0 = FromMsg(plant.sample);
    const double u0 = LeaderInput(scenario_, static_cast<double>(k) * h);
    const double rec[kLeaderFields] = {x0.x, x0.v, u0};
    record_->Append(k, rec);
    const std::int64_t stamp = WallClockNs();
    if (!leader_out_->Write(ToLeaderMsg(k, x0, stamp), &why) || (k < steps && !control_out_->Write(ToControlMsg(0, k, u0, stamp), &why)))
      spdlog::warn("leader: period {}: {}", k, why);
    const double done = clock.SinceDeadlineUs(k);
    stats.Period(late, done - late, done > period_us);
    rt_->Progress(k);
  }
  return EndLoop(*rt_, stats, h, AgentState::kDone, steps, "");
}

int PlantNode::RunRealtime() {
  const int n = scenario_.n();
  const double h = scenario_.Period();
  const int substeps = scenario_.SubSteps();
  const long long steps = scenario_.Steps();
  const double stale_us = rt_->options().stale_after_s * 1e6;
  const auto na = static_cast<std::size_t>(n) + 1;
  LoopStats stats;
  stats.SetNote(RequestRealtimePriority(rt_->options().realtime_priority));
  PeriodicClock clock(t0_ns_, h, 0.0);
  std::vector<PlantState> state(na);
  state[0] = {scenario_.leader.x0, scenario_.leader.v0};
  for (int i = 1; i <= n; ++i)
    state[static_cast<std::size_t>(i)] = {scenario_.followers[static_cast<std::size_t>(i - 1)].x0,
                                          scenario_.followers[static_cast<std::size_t>(i - 1)].v0};
  std::vector<Held<ftc_msgs::Control>> u(na);
  std::vector<double> rec(2 + 2 * na);
  std::string why;
  const auto period_us = h * 1e6;
  for (long long k = 0; k <= steps; ++k) {
    const double late = clock.SleepUntil(k);
    if (rt_->StopRequested()) return EndLoop(*rt_, stats, h, AgentState::kStopped, k, "");
    if (k > 0) {
      // Integrate [t_{k-1}, t_k] under the control each agent sent for period k-1 (or the
      // newest it sent: zero-order hold; 0 before the first one).
      {
        auto lock = rt_->bus().Lock();
        for (std::size_t a = 0; a < na; ++a) {
          Held<ftc_msgs::Control> c;
          if (TakeLatest(*control_in_[a], &c.sample, &c.source_ns) && !Check(c.sample, static_cast<int>(a))) u[a] = {c.sample, c.source_ns, true};
        }
      }
      const double t = static_cast<double>(k - 1) * h;
      for (std::size_t a = 0; a < na; ++a) {
        Account(stats, ControlTopic(static_cast<int>(a)), u[a], k - 1, stale_us);
        const double ua = u[a].valid ? u[a].sample.u() : 0.0;
        const Signal* disturbance = a == 0 ? nullptr : &scenario_.followers[a - 1].disturbance;
        state[a] = PlantAdvance(state[a], ua, disturbance, t, h, substeps);
      }
    }
    const std::int64_t stamp = WallClockNs();
    for (std::size_t a = 0; a < na; ++a) {
      if (!plant_out_[a]->Write(ToMsg(static_cast<int>(a), k, state[a], stamp), &why)) spdlog::warn("plant: period {}: {}", k, why);
    }
    rec[0] = state[0].x;
    rec[1] = state[0].v;
    for (int i = 1; i <= n; ++i) {
      rec[static_cast<std::size_t>(1 + i)] = state[static_cast<std::size_t>(i)].x;
      rec[static_cast<std::size_t>(1 + n + i)] = state[static_cast<std::size_t>(i)].v;
    }
    record_->Append(k, rec.data());
    const double done = clock.SinceDeadlineUs(k);
    stats.Period(late, done - late, done > period_us);
    rt_->Progress(k);
  }
  return EndLoop(*rt_, stats, h, AgentState::kDone, steps, "");
}

}  // namespace ftc::bus
