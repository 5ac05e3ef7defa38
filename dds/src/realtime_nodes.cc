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
            const std::string& message, double linger_s = 10.0) {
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
  rt.Finish(state, k, message, linger_s);
  return state == AgentState::kDone ? kExitDone : kExitFailed;
}

/// Decides and accounts one input for period k, and returns whether the period may use it.
/// Missing (not used at all): nothing valid held, or the sample is older than --stale-after,
/// by its send stamp or by its period (a sample of period m is (k - m) h old at t_k, however
/// recently it was sent: a sender that fell behind, say a frozen process that thaws, sends
/// fresh samples of old periods, which carried to t_k would be a guess over seconds).
/// Late: the sample used is of an earlier period (it is carried to t_k). On time otherwise.
/// A sample held for the first time also gives its transit, arrival - send stamp (LoopStats::Transit).
template <typename T>
bool Account(LoopStats& stats, RealtimeInput<T>& in, long long k, double h, double stale_us) {
  using S = LoopStats::InputStatus;
  if (in.held.valid && in.held.arrived_ns > 0 && in.held.sample.step() != in.transit_counted) {
    in.transit_counted = in.held.sample.step();
    stats.Transit(in.topic, static_cast<double>(in.held.arrived_ns - in.held.source_ns) * 1e-3);
  }
  const double age = in.held.valid ? NowMinusUs(in.held.source_ns) : 0.0;
  const double lag_us = in.held.valid ? static_cast<double>(k - in.held.sample.step()) * h * 1e6 : 0.0;
  if (!in.held.valid || age > stale_us || lag_us > stale_us) {
    stats.Input(in.topic, 0.0, S::kMissing, in.rejected);
    return false;
  }
  stats.Input(in.topic, age, in.held.sample.step() < k ? S::kLate : S::kOnTime, in.rejected);
  return true;
}

/// The velocity of an input on axis a. PlantState and LeaderState carry v, Estimate carries vhat.
inline double Velocity(const ftc_msgs::PlantState& m, int a) {
  return m.v()[static_cast<std::size_t>(a)];
}
inline double Velocity(const ftc_msgs::LeaderState& m, int a) {
  return m.v()[static_cast<std::size_t>(a)];
}
inline double Velocity(const ftc_msgs::Estimate& m, int a) {
  return m.vhat()[static_cast<std::size_t>(a)];
}

/// The (x, v) of an input on axis a: a plant's or the leader's state, an estimate's (xhat, vhat).
inline PlantState Value(const ftc_msgs::PlantState& m, int a) {
  return FromMsg(m, a);
}
inline PlantState Value(const ftc_msgs::LeaderState& m, int a) {
  return FromMsg(m, a);
}
inline PlantState Value(const ftc_msgs::Estimate& m, int a) {
  const LeaderEstimate e = FromMsg(m, a);
  return {e.xhat, e.vhat};
}

/// The acceleration of an input on axis a over its last two samples (0 with fewer). core's
/// LateAcceleration decides which late inputs are carried with it (only the leader's).
template <typename T>
double Acceleration(const RealtimeInput<T>& in, double h, int a) {
  if (!in.previous.valid) return 0.0;
  return realtime::ObservedAcceleration(Velocity(in.held.sample, a), in.held.sample.step(),
                                        Velocity(in.previous.sample, a), in.previous.sample.step(), h);
}

/// What core's real-time step needs of an input on axis a: usable, its period, its value and
/// acceleration.
template <typename T>
realtime::HeldInput ToHeld(const RealtimeInput<T>& in, bool usable, double h, int a) {
  realtime::HeldInput out;
  out.usable = usable;
  if (!usable) return out;
  out.step = in.held.sample.step();
  out.value = Value(in.held.sample, a);
  out.acceleration = Acceleration(in, h, a);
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

/// The real-time follower loop's state, carried from one period to the next.
struct FollowerNode::Realtime {
  Realtime(const FollowerNode& f)
      : h(f.scenario_.Period()),
        steps(f.scenario_.Steps()),
        i(f.index_),
        substeps(f.scenario_.SubSteps()),
        stale_us(f.rt_->options().stale_after_s * 1e6),
        lead(f.rt_->options().control_lead),
        clock(f.t0_ns_, h, FollowerPhase(i, f.scenario_.n())),
        own(f.InitialEstimates()),
        plant{f.plant_in_.get(), PlantTopic(i), i, f.limits_},
        leader{f.leader_in_.get(), kLeaderTopic, 0, f.limits_},
        period_us(h * 1e6) {
    for (int a = 0; a < f.d_; ++a) {
      applied_u[static_cast<std::size_t>(a)].assign(static_cast<std::size_t>(steps + lead) + 1, 0.0);
      own_a[static_cast<std::size_t>(a)] = realtime::OwnAcceleration(own[static_cast<std::size_t>(a)].vhat);
    }
    stats.SetScheduling(f.rt_->scheduling().policy, f.rt_->scheduling().note);
    stats.Reserve(static_cast<std::size_t>(f.scenario_.Steps()) + 1);
    for (std::size_t n = 0; n < f.est_in_.size(); ++n) {
      const int j = f.links().Union()[n].j;
      est.emplace_back(f.est_in_[n].get(), EstimateTopic(j), j, f.limits_);
    }
    est_held.resize(est.size());
    est_usable.resize(est.size());
  }
  double h;
  long long steps;
  int i;
  int substeps;
  double stale_us;
  int lead;                                ///< D: u(k + D) is computed at period k
  PerAxis<std::vector<double>> applied_u;  ///< per axis, u(m) by period, as planned
  LoopStats stats;
  PeriodicClock clock;
  PerAxis<LeaderEstimate> own;
  PerAxis<realtime::OwnAcceleration> own_a;  ///< per axis, the leader's acceleration as own sees it
  RealtimeInput<ftc_msgs::PlantState> plant;
  RealtimeInput<ftc_msgs::LeaderState> leader;
  std::vector<RealtimeInput<ftc_msgs::Estimate>> est;
  std::vector<NeighbourEstimate> nb;
  std::vector<realtime::HeldInput> est_held;
  std::vector<char> est_usable;
  std::string why;
  double period_us;
  PerAxis<realtime::FollowerPeriod> period{};  ///< the current period's result, per axis (RealtimeCompute)
};

double FollowerNode::Phase() const {
  return FollowerPhase(index_, scenario_.n());
}

int FollowerNode::RunRealtime() {
  RealtimeBegin();
  for (long long k = 0; k <= scenario_.Steps(); ++k) {
    if (auto code = RealtimePeriod(k)) return *code;
  }
  return RealtimeEnd();
}

void FollowerNode::RealtimeBegin() {
  rt_loop_ = std::make_shared<Realtime>(*this);
  Realtime& r = *rt_loop_;
  // The estimate of period 0 is the initial condition, sent one period before period 0 (where
  // period -1 would send it), so it is as fresh as every later estimate.
  r.clock.SleepUntil(-1);
  if (!est_out_->Write(ToMsg(r.i, 0, r.own.data(), d_, WallClockNs()), &r.why))
    spdlog::warn("follower {}: period 0: {}", r.i, r.why);
}

int FollowerNode::RealtimeEnd(double linger_s) {
  return EndLoop(*rt_, rt_loop_->stats, rt_loop_->h, AgentState::kDone, rt_loop_->steps, "", linger_s);
}

std::optional<int> FollowerNode::RealtimePeriod(long long k) {
  Realtime& r = *rt_loop_;
  const double late = r.clock.SleepUntil(k);
  const double wait = WaitWindow(rt_->bus(), RealtimeWindowEnd(k), [&] { return RealtimeInputsFresh(k); });
  return RealtimeStep(k, late, wait);
}

bool FollowerNode::RealtimeInputsFresh(long long k) const {
  const Realtime& r = *rt_loop_;
  if (!r.plant.Fresh(k) || (leader_in_ && !r.leader.Fresh(k))) return false;
  for (const auto& e : r.est) {
    if (!e.Fresh(k)) return false;
  }
  return true;
}

std::chrono::steady_clock::time_point FollowerNode::RealtimeDeadline(long long k) const {
  return rt_loop_->clock.At(k, Phase());
}

std::chrono::steady_clock::time_point FollowerNode::RealtimeWindowEnd(long long k) const {
  return rt_loop_->clock.At(k, kFollowerWindow);
}

std::optional<int> FollowerNode::RealtimeStep(long long k, double late, double wait) {
  Realtime& r = *rt_loop_;
  if (rt_->StopRequested()) return EndLoop(*rt_, r.stats, r.h, AgentState::kStopped, k, "");
  RealtimeCompute(k);
  ReportReach(k);
  if (auto code = RealtimeRecord(k)) return code;
  RealtimeSend(k);
  const double done = r.clock.SinceDeadlineUs(k);
  r.stats.Period(late, wait, done - late - wait, done > r.period_us);
  for (std::size_t a = 0; a < static_cast<std::size_t>(d_); ++a) {
    r.own[a] = r.period[a].next;
    r.own_a[a].Push(r.own[a].vhat);
  }
  rt_->Progress(k);
  return std::nullopt;
}

void FollowerNode::RealtimeCompute(long long k) {
  Realtime& r = *rt_loop_;
  {
    auto lock = rt_->bus().Lock();
    r.plant.Take(k);
    if (leader_in_) r.leader.Take(k);
    for (auto& e : r.est) e.Take(k);
  }
  // Which inputs the period may use (Account, once per input), and how late ones are carried
  // to t_k: RealtimeFollowerStep (core/realtime_step.h), the step `ftc simulate --network`
  // runs too, once per axis with that axis's gains (docs/dimensions.md). The graph in force at
  // t_k (graph.schedule), without the links whose samples are missing (older than
  // --stale-after): RealtimeFollowerStep leaves them out of the sums.
  const bool plant_usable = Account(r.stats, r.plant, k, r.h, r.stale_us);
  const bool leader_usable = leader_in_ && Account(r.stats, r.leader, k, r.h, r.stale_us);
  for (std::size_t n = 0; n < r.est.size(); ++n)
    r.est_usable[n] = Account(r.stats, r.est[n], k, r.h, r.stale_us) ? 1 : 0;
  for (int a = 0; a < d_; ++a) {
    const auto ax = static_cast<std::size_t>(a);
    const realtime::HeldInput plant_in = ToHeld(r.plant, plant_usable, r.h, a);
    const realtime::HeldInput leader_held =
        leader_in_ ? ToHeld(r.leader, leader_usable, r.h, a) : realtime::HeldInput{};
    for (std::size_t n = 0; n < r.est.size(); ++n) r.est_held[n] = ToHeld(r.est[n], r.est_usable[n] != 0, r.h, a);
    const FollowerConfig& cfg = plans_[ax].At(k);
    r.period[ax] = realtime::RealtimeFollowerStep(cfg, r.own[ax], plant_in, leader_in_ ? &leader_held : nullptr,
                                                  r.est_held.data(), r.applied_u[ax].data(), k, r.h, r.substeps,
                                                  r.own_a[ax].Value(r.h, cfg.u0max), r.nb, r.lead);
  }
}

void FollowerNode::ReportReach(long long k) {
  Realtime& r = *rt_loop_;
  const double t = static_cast<double>(k) * r.h;
  switch (r.stats.Isolated(!r.period[0].heard)) {  // heard: the links, the same on every axis
    case LoopStats::Reach::kCutOff:
      spdlog::warn(
          "follower {}: cut off from the leader at t = {:.3f} s (period {}): no usable sample from the leader or "
          "any neighbour; its estimate is held (velocity kept, position predicted) until one comes back",
          r.i, t, k);
      break;
    case LoopStats::Reach::kBack:
      spdlog::info("follower {}: hears the leader's state again at t = {:.3f} s (period {})", r.i, t, k);
      break;
    case LoopStats::Reach::kUnchanged:
      break;
  }
}

std::optional<int> FollowerNode::RealtimeRecord(long long k) {
  Realtime& r = *rt_loop_;
  double rec[kFollowerFields * kMaxDimension];
  for (int a = 0; a < d_; ++a) {
    const auto ax = static_cast<std::size_t>(a);
    r.applied_u[ax][static_cast<std::size_t>(k + r.lead)] = r.period[ax].u;
    // u: the control of [t_k, t_{k+1}]
    FollowerFieldsOf(rec, a, r.period[ax].plant, r.own[ax], r.applied_u[ax][static_cast<std::size_t>(k)]);
  }
  if (!record_->Append(k, rec))
    return EndLoop(*rt_, r.stats, r.h, AgentState::kFailed, k,
                   "recording period " + std::to_string(k) + ": " + record_->error());
  const double t = static_cast<double>(k) * r.h;
  for (int a = 0; a < d_; ++a) {
    const realtime::FollowerPeriod& p = r.period[static_cast<std::size_t>(a)];
    for (double v : {p.u, p.next.xhat, p.next.vhat}) {
      if (!std::isfinite(v) || std::fabs(v) > kDivergenceLimit) {
        return EndLoop(*rt_, r.stats, r.h, AgentState::kFailed, k,
                       "diverged at t = " + std::to_string(t) + " s (period " + std::to_string(k) + ")" +
                           (d_ > 1 ? " on axis " + std::to_string(a + 1) : std::string()));
      }
    }
  }
  return std::nullopt;
}

void FollowerNode::RealtimeSend(long long k) {
  Realtime& r = *rt_loop_;
  const NodeOptions& opt = rt_->options();
  const double t = static_cast<double>(k) * r.h;
  const bool muted = opt.Muted(r.i, t);  // ftc run --mute-estimate: fault injection
  PerAxis<LeaderEstimate> next{};
  PerAxis<double> u_ahead{};  ///< u(k + D) per axis
  for (int a = 0; a < d_; ++a) {
    next[static_cast<std::size_t>(a)] = r.period[static_cast<std::size_t>(a)].next;
    u_ahead[static_cast<std::size_t>(a)] = r.period[static_cast<std::size_t>(a)].u;
  }
  const std::int64_t stamp = WallClockNs();
  // The control first: the plant integrates with it at the next period's start.
  if ((k + r.lead < r.steps &&
       !control_out_->Write(ToControlMsg(r.i, k + r.lead, u_ahead.data(), d_, stamp), &r.why)) ||
      (k < r.steps && !muted && !est_out_->Write(ToMsg(r.i, k + 1, next.data(), d_, stamp), &r.why)))
    spdlog::warn("follower {}: period {}: {}", r.i, k, r.why);
}

int LeaderNode::RunRealtime() {
  const double h = scenario_.Period();
  const long long steps = scenario_.Steps();
  const double stale_us = rt_->options().stale_after_s * 1e6;
  const int lead = rt_->options().control_lead;  ///< D: u0(k + D) goes out at period k
  LoopStats stats;
  stats.SetScheduling(rt_->scheduling().policy, rt_->scheduling().note);
  stats.Reserve(static_cast<std::size_t>(steps) + 1);
  PeriodicClock clock(t0_ns_, h, kLeaderPhase);
  RealtimeInput<ftc_msgs::PlantState> plant{plant_in_.get(), PlantTopic(0), 0, limits_};
  PerAxis<PlantState> initial{};
  for (int a = 0; a < d_; ++a)
    initial[static_cast<std::size_t>(a)] = {axes_[static_cast<std::size_t>(a)].leader.x0,
                                            axes_[static_cast<std::size_t>(a)].leader.v0};
  plant.held.sample = ToMsg(0, 0, initial.data(), d_, 0);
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
    // Axis by axis, each with its own input (docs/dimensions.md).
    PerAxis<PlantState> x0{};
    double rec[kLeaderFields * kMaxDimension];
    for (int a = 0; a < d_; ++a) {
      const auto ax = static_cast<std::size_t>(a);
      x0[ax] = AdvanceLeader(axes_[ax], FromMsg(plant.held.sample, a), plant.held.sample.step(), k);
      LeaderFieldsOf(rec, a, x0[ax], LeaderInput(axes_[ax], static_cast<double>(k) * h));
    }
    if (!record_->Append(k, rec))
      return EndLoop(*rt_, stats, h, AgentState::kFailed, k,
                     "recording period " + std::to_string(k) + ": " + record_->error());
    const std::int64_t stamp = WallClockNs();
    if (!leader_out_->Write(ToLeaderMsg(k, x0.data(), d_, stamp), &why)) spdlog::warn("leader: period {}: {}", k, why);
    // u0 is known ahead: with --control-lead D it goes out D periods early (the first D at
    // period 0), so the plant has it when it integrates that period.
    const realtime::PeriodRange ahead = realtime::LeaderInputPeriods(k, lead, steps);
    for (long long m = ahead.first; m <= ahead.last; ++m) {
      PerAxis<double> u0{};
      for (int a = 0; a < d_; ++a)
        u0[static_cast<std::size_t>(a)] = LeaderInput(axes_[static_cast<std::size_t>(a)], static_cast<double>(m) * h);
      if (!control_out_->Write(ToControlMsg(0, m, u0.data(), d_, stamp), &why))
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
  const long long steps = scenario_.Steps();
  const double stale_us = rt_->options().stale_after_s * 1e6;
  const auto na = static_cast<std::size_t>(n) + 1;
  LoopStats stats;
  stats.SetScheduling(rt_->scheduling().policy, rt_->scheduling().note);
  stats.Reserve(static_cast<std::size_t>(steps) + 1);
  PeriodicClock clock(t0_ns_, h, kPlantPhase);
  std::vector<PerAxis<PlantState>> state(na);
  for (std::size_t a = 0; a < na; ++a) state[a] = InitialState(a);
  const ftc_msgs::Control no_control;  ///< u = 0 on every axis: an agent without a usable control
  std::vector<RealtimeInput<ftc_msgs::Control>> u;
  for (int a = 0; a <= n; ++a)
    u.emplace_back(control_in_[static_cast<std::size_t>(a)].get(), ControlTopic(a), a, limits_);
  const std::size_t block = 2 + 2 * static_cast<std::size_t>(n);  ///< one axis's fields (records.h)
  std::vector<double> rec(block * static_cast<std::size_t>(d_));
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
          if (!c.Arrived(k - 1)) return false;
        }
        return true;
      });
      {
        // A control of period m is in time when it arrives by t_{m+1} + kPlantWindow h, the end
        // of the window of period m + 1, which integrates [t_m, t_{m+1}] under it: its lateness
        // is its arrival (this machine's wall clock) minus that instant (control_delay.h).
        auto lock = rt_->bus().Lock();
        for (auto& c : u)
          c.Take(k - 1, [&](const Received<ftc_msgs::Control>& m) {
            const double due_ns =
                static_cast<double>(t0_ns_) + (static_cast<double>(m.sample.step() + 1) + kPlantWindow) * h * 1e9;
            stats.Lateness(c.topic, (static_cast<double>(m.arrived_ns) - due_ns) * 1e-3);
          });
      }
      const double t = static_cast<double>(k - 1) * h;
      for (std::size_t a = 0; a < na; ++a)
        Advance(state[a], a, Account(stats, u[a], k - 1, h, stale_us) ? u[a].held.sample : no_control, t);
    }
    const std::int64_t stamp = WallClockNs();
    for (std::size_t a = 0; a < na; ++a) {
      if (!plant_out_[a]->Write(ToMsg(static_cast<int>(a), k, state[a].data(), d_, stamp), &why))
        spdlog::warn("plant: period {}: {}", k, why);
    }
    for (int j = 0; j < d_; ++j) {  // axis j: x0, v0, x_1..x_N, v_1..v_N
      const auto ax = static_cast<std::size_t>(j);
      double* r = rec.data() + block * ax;
      r[0] = state[0][ax].x;
      r[1] = state[0][ax].v;
      for (int i = 1; i <= n; ++i) {
        r[static_cast<std::size_t>(1 + i)] = state[static_cast<std::size_t>(i)][ax].x;
        r[static_cast<std::size_t>(1 + n + i)] = state[static_cast<std::size_t>(i)][ax].v;
      }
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
