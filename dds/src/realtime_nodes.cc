// Real-time loops (ftc run --mode realtime). Every process wakes on absolute deadlines of a
// monotonic clock from the common start time t0, waits (at most until the end of its input
// window) for the samples of the current period, then uses the newest sample it has of each
// input (held when nothing new came: zero-order hold) and records loop statistics.
//
// The schedule of a period (who wakes when, waits how long) and a follower's period are core's
// (core/realtime_step.h), shared with `ftc simulate --network`, which predicts these loops.
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>

#include "ftc/dds/nodes.h"
#include "ftc/metrics.h"
#include "ftc/realtime_step.h"
#include "ftc/run_output.h"

namespace ftc::bus {

namespace {

using realtime::FollowerPhase;
using realtime::kFollowerWindow;
using realtime::kLeaderPhase;
using realtime::kLeaderWindow;
using realtime::kPlantPhase;
using realtime::kPlantWindow;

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

/// The (x, v) of an input: a plant's or the leader's state, an estimate's (xhat, vhat).
inline PlantState Value(const ftc_msgs::PlantState& m) {
  return {m.x(), m.v()};
}
inline PlantState Value(const ftc_msgs::LeaderState& m) {
  return {m.x(), m.v()};
}
inline PlantState Value(const ftc_msgs::Estimate& m) {
  return {m.xhat(), m.vhat()};
}

/// The acceleration of an input over its last two samples (0 with fewer). core's
/// LateAcceleration decides which late inputs are carried with it (only the leader's).
template <typename T>
double Acceleration(const RealtimeInput<T>& in, double h) {
  if (!in.previous.valid) return 0.0;
  return realtime::ObservedAcceleration(Velocity(in.held.sample), in.held.sample.step(), Velocity(in.previous.sample),
                                        in.previous.sample.step(), h);
}

/// What core's real-time step needs of an input: usable, its period, its value and acceleration.
template <typename T>
realtime::HeldInput ToHeld(const RealtimeInput<T>& in, bool usable, double h) {
  realtime::HeldInput out;
  out.usable = usable;
  if (!usable) return out;
  out.step = in.held.sample.step();
  out.value = Value(in.held.sample);
  out.acceleration = Acceleration(in, h);
  return out;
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
  const int i = index_;
  const int substeps = scenario_.SubSteps();
  const double stale_us = rt_->options().stale_after_s * 1e6;
  const int lead = rt_->options().control_lead;  ///< D: u(k + D) is computed at period k
  std::vector<double> applied_u(static_cast<std::size_t>(steps + lead) + 1, 0.0);  ///< u(m) by period, as planned
  LoopStats stats;
  stats.SetScheduling(rt_->scheduling().policy, rt_->scheduling().note);
  PeriodicClock clock(t0_ns_, h, FollowerPhase(i, scenario_.n()));
  LeaderEstimate own{scenario_.followers[static_cast<std::size_t>(i - 1)].xhat0,
                     scenario_.followers[static_cast<std::size_t>(i - 1)].vhat0};
  RealtimeInput<ftc_msgs::PlantState> plant{plant_in_.get(), PlantTopic(i), i, limits_};
  RealtimeInput<ftc_msgs::LeaderState> leader{leader_in_.get(), kLeaderTopic, 0, limits_};
  std::vector<RealtimeInput<ftc_msgs::Estimate>> est;
  for (std::size_t n = 0; n < est_in_.size(); ++n) {
    const int j = plan_.Union()[n].j;
    est.emplace_back(est_in_[n].get(), EstimateTopic(j), j, limits_);
  }
  std::vector<NeighbourEstimate> nb;
  std::vector<realtime::HeldInput> est_held(est.size());
  const NodeOptions& opt = rt_->options();
  auto muted = [&](long long k) {  // ftc run --mute-estimate: fault injection
    const double t = static_cast<double>(k) * h;
    return t >= opt.mute_from_s && t < opt.mute_to_s;
  };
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
    // Which inputs the period may use (Account), and how late ones are carried to t_k:
    // RealtimeFollowerStep (core/realtime_step.h), the step `ftc simulate --network` runs too.
    const realtime::HeldInput plant_in = ToHeld(plant, Account(stats, plant, k, h, stale_us), h);
    const realtime::HeldInput leader_held =
        leader_in_ ? ToHeld(leader, Account(stats, leader, k, h, stale_us), h) : realtime::HeldInput{};
    for (std::size_t n = 0; n < est.size(); ++n)
      est_held[n] = ToHeld(est[n], Account(stats, est[n], k, h, stale_us), h);
    // The graph in force at t_k (graph.schedule), without the links whose samples are missing
    // (older than --stale-after): RealtimeFollowerStep leaves them out of the sums.
    const FollowerConfig& c = plan_.At(k);
    const realtime::FollowerPeriod p =
        realtime::RealtimeFollowerStep(c, own, plant_in, leader_in_ ? &leader_held : nullptr, est_held.data(),
                                       applied_u.data(), k, h, substeps, nb, lead);
    switch (stats.Isolated(!p.heard)) {
      case LoopStats::Reach::kCutOff:
        spdlog::warn(
            "follower {}: cut off from the leader at t = {:.3f} s (period {}): no usable sample from the leader or "
            "any neighbour; its estimate is held (velocity kept, position predicted) until one comes back",
            i, static_cast<double>(k) * h, k);
        break;
      case LoopStats::Reach::kBack:
        spdlog::info("follower {}: hears the leader's state again at t = {:.3f} s (period {})", i,
                     static_cast<double>(k) * h, k);
        break;
      case LoopStats::Reach::kUnchanged:
        break;
    }
    const LeaderEstimate next = p.next;
    applied_u[static_cast<std::size_t>(k + lead)] = p.u;
    const double u = applied_u[static_cast<std::size_t>(k)];  // the control of [t_k, t_{k+1}]
    const double t = static_cast<double>(k) * h;
    const double rec[kFollowerFields] = {p.plant.x, p.plant.v, own.xhat, own.vhat, u};
    if (!record_->Append(k, rec))
      return EndLoop(*rt_, stats, h, AgentState::kFailed, k,
                     "recording period " + std::to_string(k) + ": " + record_->error());
    for (double v : {p.u, next.xhat, next.vhat}) {
      if (!std::isfinite(v) || std::fabs(v) > kDivergenceLimit) {
        return EndLoop(*rt_, stats, h, AgentState::kFailed, k,
                       "diverged at t = " + std::to_string(t) + " s (period " + std::to_string(k) + ")");
      }
    }
    const std::int64_t stamp = WallClockNs();
    // The control first: the plant integrates with it at the next period's start.
    if ((k + lead < steps && !control_out_->Write(ToControlMsg(i, k + lead, p.u, stamp), &why)) ||
        (k < steps && !muted(k) && !est_out_->Write(ToMsg(i, k + 1, next, stamp), &why)))
      spdlog::warn("follower {}: period {}: {}", i, k, why);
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
  const int lead = rt_->options().control_lead;  ///< D: u0(k + D) goes out at period k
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
    if (!leader_out_->Write(ToLeaderMsg(k, x0, stamp), &why)) spdlog::warn("leader: period {}: {}", k, why);
    // u0 is known ahead: with --control-lead D it goes out D periods early (the first D at
    // period 0), so the plant has it when it integrates that period.
    const realtime::PeriodRange ahead = realtime::LeaderInputPeriods(k, lead, steps);
    for (long long m = ahead.first; m <= ahead.last; ++m) {
      if (!control_out_->Write(ToControlMsg(0, m, LeaderInput(scenario_, static_cast<double>(m) * h), stamp), &why))
        spdlog::warn("leader: period {}: {}", k, why);
    }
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
