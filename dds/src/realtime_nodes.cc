// Real-time loops (ftc run --mode realtime). Every process wakes on absolute deadlines of a
// monotonic clock from the common start time t0, waits (at most until the end of its input
// window) for the samples of the current period, then uses the newest sample it has of each
// input (held when nothing new came: zero-order hold) and records loop statistics.
//
// Schedule of period k, in fractions of h after t_k = t0 + k h (docs/processes.md):
//   plant       wakes 0.00, waits for every u_a(k-1) until 0.20, integrates [t_{k-1}, t_k], sends x(k)
//   leader      wakes 0.10, waits for x_0(k) until 0.50, sends its state of period k and u_0(k)
//   follower i  wakes 0.25 + 0.35 (i-1)/(N-1), waits for x_i(k), the leader and its neighbours
//               until 0.85, sends u_i(k) and its estimate of period k+1
// When every sample is on time this is exactly the sampled-data semantics of `ftc simulate`
// with period h (u(k) acts on [t_k, t_{k+1}]), so the two can be compared sample by sample.
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>

#include "ftc/dds/nodes.h"
#include "ftc/metrics.h"
#include "ftc/run_output.h"

namespace ftc::bus {

namespace {

constexpr double kPlantPhase = 0.0;
constexpr double kPlantWindow = 0.2;
constexpr double kLeaderPhase = 0.1;
constexpr double kLeaderWindow = 0.5;
constexpr double kFollowerFirst = 0.25;  ///< follower 1 wakes here, follower N at kFollowerLast
constexpr double kFollowerLast = 0.6;
constexpr double kFollowerWindow = 0.85;

/// Followers wake one after another, not all at once on two cores.
double FollowerPhase(int i, int n) {
  return n <= 1 ? kFollowerFirst : kFollowerFirst + (kFollowerLast - kFollowerFirst) * (i - 1) / (n - 1);
}

double NowMinusUs(std::int64_t source_ns) {
  return static_cast<double>(WallClockNs() - source_ns) * 1e-3;
}

/// Writes loop.json and timeline.csv; returns the first error ("cannot write PATH: reason"),
/// empty when both were written (a half-written file is removed, never left as a result).
std::string WriteStats(const NodeRuntime& rt, const LoopStats& stats, double rate_hz) {
  const std::string base = rt.options().run_dir + "/records/" + rt.name();
  std::string error = WriteTextFile(base + ".loop.json", stats.ToJson(rate_hz).dump(2) + "\n");
  if (error.empty()) error = WriteTextFile(base + ".timeline.csv", stats.TimelineCsv());
  return error;
}

/// Ends a loop: writes the statistics, reports the final state, returns the exit code.
int EndLoop(NodeRuntime& rt, const LoopStats& stats, double h, AgentState state, long long k,
            const std::string& message) {
  if (const std::string error = WriteStats(rt, stats, 1.0 / h); !error.empty()) {
    spdlog::error("{}: {}", rt.name(), error);
    if (state == AgentState::kDone) {  // the loop ran, but its statistics are lost: say so
      rt.Finish(AgentState::kFailed, k, error);
      return kExitFailed;
    }
  }
  if (state == AgentState::kStopped) {
    rt.Report(state, k - 1, "stopped at period " + std::to_string(k));
    return kExitStopped;
  }
  rt.Finish(state, k, message);
  return state == AgentState::kDone ? kExitDone : kExitFailed;
}

/// Decides and accounts one input for period k, and returns whether the period may use it.
/// Missing (not used at all): nothing valid held, or the sample is older than --stale-after,
/// by its send stamp or by its period (a sample of period m is (k - m) h old at t_k, however
/// recently it was sent: a sender that fell behind, say a frozen process that thaws, sends
/// fresh samples of old periods, which carried to t_k would be a guess over seconds).
/// Late: the sample used is of an earlier period (it is carried to t_k). On time otherwise.
template <typename T>
bool Account(LoopStats& stats, const RealtimeInput<T>& in, long long k, double h, double stale_us) {
  using S = LoopStats::InputStatus;
  const double age = in.held.valid ? NowMinusUs(in.held.source_ns) : 0.0;
  const double lag_us = in.held.valid ? static_cast<double>(k - in.held.sample.step()) * h * 1e6 : 0.0;
  if (!in.held.valid || age > stale_us || lag_us > stale_us) {
    stats.Input(in.topic, 0.0, S::kMissing, in.rejected);
    return false;
  }
  stats.Input(in.topic, age, in.held.sample.step() < k ? S::kLate : S::kOnTime, in.rejected);
  return true;
}

/// The velocity of an input. PlantState and LeaderState carry v, Estimate carries vhat.
inline double Velocity(const ftc_msgs::PlantState& m) {
  return m.v();
}
inline double Velocity(const ftc_msgs::LeaderState& m) {
  return m.v();
}
inline double Velocity(const ftc_msgs::Estimate& m) {
  return m.vhat();
}

/// The acceleration of an input over its last two samples (0 with fewer). core's
/// LateAcceleration decides which late inputs are carried with it (only the leader's).
template <typename T>
double Acceleration(const RealtimeInput<T>& in, double h) {
  if (!in.previous.valid) return 0.0;
  const auto periods = static_cast<double>(in.held.sample.step() - in.previous.sample.step());
  return (Velocity(in.held.sample) - Velocity(in.previous.sample)) / (periods * h);
}

/// Waits until fresh() (under the bus lock) or the end of the input window; returns the wait in us.
template <typename Fresh>
double WaitWindow(Bus& bus, std::chrono::steady_clock::time_point until, Fresh fresh) {
  const auto start = std::chrono::steady_clock::now();
  bus.WaitUntil(until, fresh);
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int FollowerNode::RunRealtime() {
  const double h = scenario_.Period();
  const long long steps = scenario_.Steps();
  const int i = config_.index;
  const int substeps = scenario_.SubSteps();
  const double stale_us = rt_->options().stale_after_s * 1e6;
  std::vector<double> applied_u(static_cast<std::size_t>(steps) + 1, 0.0);  ///< u(k) by period, for CarryOwnPlant
  LoopStats stats;
  stats.SetScheduling(rt_->scheduling().policy, rt_->scheduling().note);
  PeriodicClock clock(t0_ns_, h, FollowerPhase(i, scenario_.n()));
  LeaderEstimate own{scenario_.followers[static_cast<std::size_t>(i - 1)].xhat0,
                     scenario_.followers[static_cast<std::size_t>(i - 1)].vhat0};
  RealtimeInput<ftc_msgs::PlantState> plant{plant_in_.get(), PlantTopic(i), i, limits_};
  RealtimeInput<ftc_msgs::LeaderState> leader{leader_in_.get(), kLeaderTopic, 0, limits_};
  std::vector<RealtimeInput<ftc_msgs::Estimate>> est;
  for (std::size_t n = 0; n < est_in_.size(); ++n) {
    const int j = config_.neighbours[n].j;
    est.emplace_back(est_in_[n].get(), EstimateTopic(j), j, limits_);
  }
  std::vector<NeighbourEstimate> nb;
  std::string why;
  const auto period_us = h * 1e6;
  // The estimate of period 0 is the initial condition, sent one period before period 0 (where
  // period -1 would send it), so it is as fresh as every later estimate.
  clock.SleepUntil(-1);
  if (!est_out_->Write(ToMsg(i, 0, own, WallClockNs()), &why)) spdlog::warn("follower {}: period 0: {}", i, why);
  for (long long k = 0; k <= steps; ++k) {
    const double late = clock.SleepUntil(k);
    if (rt_->StopRequested()) return EndLoop(*rt_, stats, h, AgentState::kStopped, k, "");
    const double wait = WaitWindow(rt_->bus(), clock.At(k, kFollowerWindow), [&] {
      if (!plant.Fresh(k) || (leader_in_ && !leader.Fresh(k))) return false;
      for (const auto& e : est) {
        if (!e.Fresh(k)) return false;
      }
      return true;
    });
    {
      auto lock = rt_->bus().Lock();
      plant.Take(k);
      if (leader_in_) leader.Take(k);
      for (auto& e : est) e.Take(k);
    }
    const bool plant_ok = Account(stats, plant, k, h, stale_us);
    const bool leader_ok = leader_in_ && Account(stats, leader, k, h, stale_us);
    // A sample of an earlier period m < k (this period's did not come in time) is carried to
    // t_k along the double integrator: the leader's with the acceleration seen over its last
    // two samples, a neighbour's estimate with that acceleration clamped to |a| <= u0max
    // (LateAcceleration: unclamped, it diverges when inputs stay late), the own plant sample
    // with the controls this follower applied since (CarryOwnPlant). On time, the samples are
    // used as they are, bit for bit.
    auto lag = [&](long long m) { return static_cast<double>(k - m) * h; };
    nb.clear();
    for (std::size_t n = 0; n < est.size(); ++n) {
      // A neighbour never heard from, or not for --stale-after, is left out of the sums.
      if (!Account(stats, est[n], k, h, stale_us)) continue;
      const auto& e = est[n].held.sample;
      const double a = LateAcceleration(LateInput::kNeighbourEstimate, Acceleration(est[n], h), config_.u0max);
      const PlantState p = PredictHeld({e.xhat(), e.vhat()}, a, lag(e.step()));
      nb.push_back({config_.neighbours[n].weight, p.x, p.v});
    }
    FollowerInput in;
    in.own = own;
    in.neighbours = nb.data();
    in.neighbour_count = nb.size();
    if (leader_ok)
      in.leader = PredictHeld(FromMsg(leader.held.sample),
                              LateAcceleration(LateInput::kLeader, Acceleration(leader, h), config_.u0max),
                              lag(leader.held.sample.step()));
    FollowerConfig cfg = config_;
    if (!leader_ok) cfg.b = 0.0;
    const double t = static_cast<double>(k) * h;
    const LeaderEstimate next = FollowerObserve(cfg, in, t, h);
    double u = 0.0;
    if (plant_ok) {
      const long long m = plant.held.sample.step();
      in.plant = CarryOwnPlant(FromMsg(plant.held.sample), &applied_u[static_cast<std::size_t>(m)], m, k, h, substeps);
      u = FollowerControl(cfg, in, next, t, h);
    }
    applied_u[static_cast<std::size_t>(k)] = u;
    const double rec[kFollowerFields] = {in.plant.x, in.plant.v, own.xhat, own.vhat, u};
    if (!record_->Append(k, rec))
      return EndLoop(*rt_, stats, h, AgentState::kFailed, k,
                     "recording period " + std::to_string(k) + ": " + record_->error());
    for (double v : {u, next.xhat, next.vhat}) {
      if (!std::isfinite(v) || std::fabs(v) > kDivergenceLimit) {
        return EndLoop(*rt_, stats, h, AgentState::kFailed, k,
                       "diverged at t = " + std::to_string(t) + " s (period " + std::to_string(k) + ")");
      }
    }
    const std::int64_t stamp = WallClockNs();
    // The control first: the plant integrates with it at the next period's start.
    if (k < steps) {
      if (!control_out_->Write(ToControlMsg(i, k, u, stamp), &why) ||
          !est_out_->Write(ToMsg(i, k + 1, next, stamp), &why))
        spdlog::warn("follower {}: period {}: {}", i, k, why);
    }
    const double done = clock.SinceDeadlineUs(k);
    stats.Period(late, wait, done - late - wait, done > period_us);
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
  stats.SetScheduling(rt_->scheduling().policy, rt_->scheduling().note);
  PeriodicClock clock(t0_ns_, h, kLeaderPhase);
  RealtimeInput<ftc_msgs::PlantState> plant{plant_in_.get(), PlantTopic(0), 0, limits_};
  plant.held.sample = ToMsg(0, 0, PlantState{scenario_.leader.x0, scenario_.leader.v0}, 0);
  std::string why;
  const auto period_us = h * 1e6;
  for (long long k = 0; k <= steps; ++k) {
    const double late = clock.SleepUntil(k);
    if (rt_->StopRequested()) return EndLoop(*rt_, stats, h, AgentState::kStopped, k, "");
    const double wait = WaitWindow(rt_->bus(), clock.At(k, kLeaderWindow), [&] { return plant.Fresh(k); });
    {
      auto lock = rt_->bus().Lock();
      plant.Take(k);
    }
    Account(stats, plant, k, h, stale_us);
    // The leader's state of period k: the plant's, or, if that came late, the plant's last one
    // carried to t_k with the leader's own input (the leader has no disturbance, so this is
    // what the plant integrates, bit for bit, when it had every u_0 in time). Sending the old
    // state labelled k would hand every linked follower a state one period off.
    const PlantState x0 = AdvanceLeader(scenario_, FromMsg(plant.held.sample), plant.held.sample.step(), k);
    const double u0 = LeaderInput(scenario_, static_cast<double>(k) * h);
    const double rec[kLeaderFields] = {x0.x, x0.v, u0};
    if (!record_->Append(k, rec))
      return EndLoop(*rt_, stats, h, AgentState::kFailed, k,
                     "recording period " + std::to_string(k) + ": " + record_->error());
    const std::int64_t stamp = WallClockNs();
    if (!leader_out_->Write(ToLeaderMsg(k, x0, stamp), &why) ||
        (k < steps && !control_out_->Write(ToControlMsg(0, k, u0, stamp), &why)))
      spdlog::warn("leader: period {}: {}", k, why);
    const double done = clock.SinceDeadlineUs(k);
    stats.Period(late, wait, done - late - wait, done > period_us);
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
  stats.SetScheduling(rt_->scheduling().policy, rt_->scheduling().note);
  PeriodicClock clock(t0_ns_, h, kPlantPhase);
  std::vector<PlantState> state(na);
  state[0] = {scenario_.leader.x0, scenario_.leader.v0};
  for (int i = 1; i <= n; ++i)
    state[static_cast<std::size_t>(i)] = {scenario_.followers[static_cast<std::size_t>(i - 1)].x0,
                                          scenario_.followers[static_cast<std::size_t>(i - 1)].v0};
  std::vector<RealtimeInput<ftc_msgs::Control>> u;
  for (int a = 0; a <= n; ++a)
    u.emplace_back(control_in_[static_cast<std::size_t>(a)].get(), ControlTopic(a), a, limits_);
  std::vector<double> rec(2 + 2 * na);
  std::string why;
  const auto period_us = h * 1e6;
  for (long long k = 0; k <= steps; ++k) {
    const double late = clock.SleepUntil(k);
    if (rt_->StopRequested()) return EndLoop(*rt_, stats, h, AgentState::kStopped, k, "");
    double wait = 0.0;
    if (k > 0) {
      // Integrate [t_{k-1}, t_k] under the control each agent sent for period k-1 (or the
      // newest it sent: zero-order hold; 0 before the first one).
      wait = WaitWindow(rt_->bus(), clock.At(k, kPlantWindow), [&] {
        for (const auto& c : u) {
          if (!c.Fresh(k - 1)) return false;
        }
        return true;
      });
      {
        auto lock = rt_->bus().Lock();
        for (auto& c : u) c.Take(k - 1);
      }
      const double t = static_cast<double>(k - 1) * h;
      for (std::size_t a = 0; a < na; ++a) {
        const double ua = Account(stats, u[a], k - 1, h, stale_us) ? u[a].held.sample.u() : 0.0;
        const Signal* disturbance = a == 0 ? nullptr : &scenario_.followers[a - 1].disturbance;
        state[a] = PlantAdvance(state[a], ua, disturbance, t, h, substeps);
      }
    }
    const std::int64_t stamp = WallClockNs();
    for (std::size_t a = 0; a < na; ++a) {
      if (!plant_out_[a]->Write(ToMsg(static_cast<int>(a), k, state[a], stamp), &why))
        spdlog::warn("plant: period {}: {}", k, why);
    }
    rec[0] = state[0].x;
    rec[1] = state[0].v;
    for (int i = 1; i <= n; ++i) {
      rec[static_cast<std::size_t>(1 + i)] = state[static_cast<std::size_t>(i)].x;
      rec[static_cast<std::size_t>(1 + n + i)] = state[static_cast<std::size_t>(i)].v;
    }
    if (!record_->Append(k, rec.data()))
      return EndLoop(*rt_, stats, h, AgentState::kFailed, k,
                     "recording period " + std::to_string(k) + ": " + record_->error());
    const double done = clock.SinceDeadlineUs(k);
    stats.Period(late, wait, done - late - wait, done > period_us);
    rt_->Progress(k);
  }
  return EndLoop(*rt_, stats, h, AgentState::kDone, steps, "");
}

}  // namespace ftc::bus
