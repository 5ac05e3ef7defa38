#pragma once
// What every agent process shares: options, the bus, status reports to the orchestrator,
// START/STOP commands, the stop flag, and bounded waits that name what they wait for.
//
// Lifecycle: create entities -> wait until every expected peer is matched (report READY) ->
// wait for START -> run -> report DONE/FAILED -> wait for STOP (bounded) -> exit.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ftc/dds/bus.h"
#include "ftc/dds/run_key.h"
#include "ftc/dds/translate.h"
#include "ftc/logging.h"
#include "ftc/scenario.h"
#include "ftc/stop_signal.h"

namespace CLI {
class App;
class Validator;
}  // namespace CLI

namespace ftc::bus {

struct NodeOptions {
  std::string run_dir;  ///< holds scenario.yaml; records/ and logs/ are written here
  Mode mode = Mode::kLockstep;
  BusOptions bus;
  LogOptions log;  ///< --log-level, --quiet (ftc/logging.h)
  double discovery_timeout_s = 30.0;
  double input_timeout_s = 30.0;   ///< lock-step: fail when an input is missing this long
  double rate_hz = 1000.0;         ///< real time: loop rate
  double stale_after_s = 0.05;     ///< real time: a sample older than this counts as missing
  int control_lead = 0;            ///< real time: controls computed this many periods ahead (realtime_step.h)
  bool realtime_priority = false;  ///< real time: ask for SCHED_FIFO and mlockall
  std::string control_writer;      ///< the orchestrator's run-control writer (GUID); empty: any
  /// The run key (run_key.h, --run-key): statuses are signed with it, and START/STOP without
  /// its mac are dropped. Absent only for an agent run by hand, outside `ftc run`.
  std::optional<RunKey> run_key;
  /// Follower, real time, fault injection: no estimate is sent over [from, to) s (to <= from:
  /// never muted). Cuts every link from this follower (ftc run --mute-estimate).
  double mute_from_s = 0.0;
  double mute_to_s = 0.0;
  /// The muted follower: 0 for this process's own ("FROM:TO"), I in an agent host ("I:FROM:TO").
  int mute_agent = 0;
  /// Whether follower i sends no estimate at time t (the window above).
  [[nodiscard]] bool Muted(int i, double t) const {
    return (mute_agent == 0 || mute_agent == i) && t >= mute_from_s && t < mute_to_s;
  }
  /// Whether follower i has a mute window at all.
  [[nodiscard]] bool MutesFollower(int i) const {
    return (mute_agent == 0 || mute_agent == i) && mute_to_s > mute_from_s;
  }
};

/// A --mute-estimate window: "FROM:TO" (an agent's) or "I:FROM:TO" (ftc run's), 0 <= FROM < TO.
struct MuteWindow {
  int agent = 0;  ///< follower I (0 in an agent's own "FROM:TO")
  double from_s = 0.0;
  double to_s = 0.0;
};
/// Parses a window; nullopt for an empty text; throws std::invalid_argument naming what is wrong.
std::optional<MuteWindow> ParseMute(const std::string& text, bool with_agent);
/// CLI11 check of ParseMute.
CLI::Validator MuteSpec(bool with_agent);
/// Whether a window names its follower ("I:FROM:TO", two colons), as an agent host's does.
bool MuteNamesAgent(const std::string& text);

/// Checks a --network SPEC (ParseLinkModel): every error, each naming its key.
CLI::Validator NetworkSpec();

/// Adds the options every agent process takes (--run-dir, --domain, --partition, ...).
void AddNodeOptions(CLI::App& app, NodeOptions& o);

/// Loads <run_dir>/scenario.yaml (validated). Throws on error.
Scenario LoadRunScenario(const NodeOptions& o);

/// A readiness condition: `matched()` must reach `expected`.
struct Expectation {
  std::string what;
  std::function<int()> matched;
  int expected = 1;
};

/// What a real-time process was granted: `policy` is "fifo" (SCHED_FIFO as asked), "refused"
/// (asked, but the system said no: normal scheduling) or "normal" (not asked); `note` says it
/// in words, with the reasons.
struct Scheduling {
  std::string policy;
  std::string note;
};

/// A bus several agents share: one participant of an agent host (agent_host.h), on which each
/// agent makes its own NodeRuntime, status writer, control reader, topics' readers and writers.
/// `scheduling` is what the host's RequestRealtimePriority granted (made before the bus).
struct SharedBus {
  std::shared_ptr<Bus> bus;
  Scheduling scheduling;
};

class NodeRuntime {
 public:
  /// agent: 0 leader, 1..N followers, N+1 plant. name: for logs ("follower-3"). `shared`: the
  /// host's bus to make this agent's entities on (nullptr: a participant of its own). Its owner
  /// shuts it down (Bus::Shutdown) before any agent on it is destroyed.
  NodeRuntime(const NodeOptions& o, int agent, std::string name, int n_agents, const SharedBus* shared = nullptr);
  ~NodeRuntime();

  Bus& bus() { return *bus_; }
  /// A writer / reader of this agent on the bus: its writers are what READY reports, its
  /// readers what START's writer table and the foreign count apply to, so agents sharing a bus
  /// never see each other's.
  /// `resend_depth`: where lock-step is repaired by resending (LockstepResends), how many of
  /// its last samples the writer writes again while this agent's period waits (ResendWriters):
  /// as many as a reader may still lack. A follower's neighbours are at most one period behind
  /// its last estimate, the plant lacks at most a writer's last control, a follower at most the
  /// plant's last state; the leader may lead a follower by the plant's window.
  template <typename T>
  std::unique_ptr<Writer<T>> MakeWriter(const std::string& topic, Qos qos, std::size_t resend_depth = 2) {
    auto w = bus_->MakeWriter<T>(topic, qos);
    if (qos == Qos::kLockstep && LockstepResends(bus_->options())) w->KeepForResend(resend_depth);
    writers_.emplace_back(topic, w.get());
    return w;
  }
  /// Writes every data writer's kept samples again (WriterBase::Resend); returns how many.
  int ResendWriters();
  /// While Linger waits, calls `repair` (the lock-step driver's resend: a neighbour may still
  /// lack this agent's last samples): at once, then after `period_s`, each wait twice the one
  /// before, at most 2^kLockstepResendDoublings times `period_s`. Empty: nothing.
  void SetLingerRepair(std::function<void()> repair, double period_s);
  template <typename T>
  std::unique_ptr<Reader<T>> MakeReader(const std::string& topic, Qos qos) {
    auto r = bus_->MakeReader<T>(topic, qos);
    readers_.push_back(r.get());
    return r;
  }
  /// Shuts the bus down when this agent owns it (idempotent); a shared bus is its host's.
  void ShutdownOwnBus();
  const NodeOptions& options() const { return options_; }
  const std::string& name() const { return name_; }

  void Report(AgentState s, long long step, const std::string& message = "");
  /// Progress report, rate-limited to ~4 Hz.
  void Progress(long long step);

  /// Waits until all expectations hold; reports READY. False (FAILED reported) on timeout/stop.
  bool WaitMatched(const std::vector<Expectation>& e);
  /// Waits for START; false on STOP/signal. t0_ns receives the announced start time. START's
  /// writer table is applied to every reader: from then on each topic takes the samples of
  /// its one writer in the run only (bus.h), the rest count as foreign.
  bool WaitStart(std::int64_t* t0_ns);
  /// Signal or STOP command.
  bool StopRequested();

  /// Reports the final state and waits (at most `linger_s`) for STOP so peers get the last samples.
  void Finish(AgentState s, long long step, const std::string& message, double linger_s = 10.0);
  /// Waits (at most `linger_s`) for STOP.
  void Linger(double linger_s);

  std::string RecordPath() const;
  /// True when a run-control sample (STOP) waits to be read; call under the bus lock.
  bool ControlPending() const { return !control_->empty(); }
  /// Bus::WaitUntil(deadline, pred) for a predicate that only run control can make true: only
  /// deliveries to the run-control reader (and Notify) evaluate it.
  template <typename Pred>
  bool WaitForControl(std::chrono::steady_clock::time_point deadline, Pred pred) {
    return bus_->WaitUntil(deadline, pred, control_.get());
  }
  /// What RequestRealtimePriority granted this process (real-time mode), for the loop statistics.
  const Scheduling& scheduling() const { return scheduling_; }

 private:
  /// Applies START's writer table; false (FAILED reported) when it is malformed or leaves a
  /// topic this process reads without a writer.
  bool ApplyWriterTable(const std::string& text);

  NodeOptions options_;
  int agent_;
  std::string name_;
  std::shared_ptr<Bus> bus_;
  bool owns_bus_ = true;
  std::vector<std::pair<std::string, WriterBase*>> writers_;  ///< this agent's data writers, by topic
  std::vector<ReaderBase*> readers_;                          ///< this agent's data readers
  std::vector<ReaderBase*> Readers() const;                   ///< readers_ and the run-control reader
  std::unique_ptr<Writer<ftc_msgs::AgentStatus>> status_;
  std::unique_ptr<Reader<ftc_msgs::RunControl>> control_;
  bool stop_command_ = false;
  /// Whether a run-control command is the orchestrator's: its mac under the run key, and a seq
  /// above every one taken before (a replay is not). Dropped ones are counted as foreign. It
  /// is the control reader's admission (bus.h SetAdmission): under the bus mutex.
  bool Genuine(const ftc_msgs::RunControl& c);
  long long control_seq_ = 0;  ///< the newest genuine command's seq
  long long status_seq_ = 0;   ///< seq of the last status written
  std::chrono::steady_clock::time_point last_progress_{};
  std::chrono::steady_clock::duration progress_interval_;  ///< between progress reports (Progress)
  AgentState state_ = AgentState::kStarting;
  double clock_offset_s_ = 0.0;
  Scheduling scheduling_;
  std::function<void()> linger_repair_;
  double linger_repair_s_ = 0.0;
};

/// Exit codes of the agent processes.
constexpr int kExitDone = 0;
constexpr int kExitFailed = 4;
constexpr int kExitStopped = 3;

/// The lock-step loop the leader, the followers and the plant share.
///
/// Threading: every period runs on the thread that calls Run(), the agent's own (the main
/// thread of its process, or its thread in an agent host), never on a DDS thread and never two
/// at a time. A DDS listener only queues the sample (bus.h); under the bus mutex it evaluates
/// this agent's wait predicate, which holds once every input of the period is there (`ready`),
/// and only then wakes the agent's thread: one wake-up per period, on its last input. Between
/// periods the thread ends the run on completion, failure, STOP, or an input missing for
/// `input_timeout_s`, says every second what it waits for, and resends where lock-step is
/// repaired by resending.
///
/// `step()` takes the next period if every input of it is there and returns whether it took
/// one (then it is called again); it ends the run with Done() or Fail(). `ready(k)` says whether
/// period k can be stepped: it is called under the bus mutex, by a delivering thread while Run
/// waits (so it may read what step() writes), and must neither change anything nor allocate.
/// `missing(k)` names what period k still lacks (under the bus lock).
class LockstepDriver {
 public:
  LockstepDriver(NodeRuntime& rt, std::function<bool()> step, std::function<bool(long long)> ready,
                 std::function<std::string(long long)> missing);
  LockstepDriver(const LockstepDriver&) = delete;
  LockstepDriver& operator=(const LockstepDriver&) = delete;

  /// Steps and watches on the calling thread until the run ends. Returns the process's exit code.
  int Run();

  /// The period whose inputs are awaited: `step()` moves it on.
  long long period() const { return period_.load(); }
  void SetPeriod(long long k) {
    if (period_.exchange(k) != k && resends_) Moved();
  }
  /// Resends so far (LockstepResends): how often this agent wrote its last samples again.
  long long resends() const { return resends_count_.load(); }
  /// The first wait of a period before it resends, as the periods so far set it.
  std::chrono::steady_clock::duration resend_after() const { return ResendAfter(); }
  /// Ends the run as complete at step `last`. Returns false, for `return Done(...)` in step().
  bool Done(long long last);
  /// Ends the run as failed at `period` with `message`. Returns false.
  bool Fail(long long period, std::string message);

 private:
  enum class Outcome { kRunning, kDone, kFailed };

  /// Steps while periods are ready (step() returns true) and the run goes on.
  void StepReady();
  /// The run's end once it has one: Finish reported, the exit code; nullopt while it runs.
  std::optional<int> Ended();
  /// Every second without progress: the report of what is missing, or the failure once the
  /// input timeout has passed (the exit code).
  std::optional<int> Watch(std::chrono::steady_clock::time_point now);
  /// Writes this agent's last samples again (LockstepResends).
  void Resend();
  /// The period moved: notes when, and how long it took (typical_ns_).
  void Moved();
  /// How long a period waits before a resend: kLockstepResendTypical times the typical period,
  /// within [kLockstepResendS, kLockstepResendMaxS].
  std::chrono::steady_clock::duration ResendAfter() const;
  /// When a period that has not moved is due for a resend: ResendAfter() after it last moved,
  /// and LockstepResendWait(ResendAfter(), n) after the last resend when n were sent in it.
  std::chrono::steady_clock::time_point ResendDue() const;
  /// When the thread wakes next without an input: at the next report, or, with resends, at
  /// ResendDue(), and every 100 ms at least (a signal's stop request).
  std::chrono::steady_clock::time_point NextWake(std::chrono::steady_clock::time_point next_report) const;

  NodeRuntime& rt_;
  std::function<bool()> step_;
  std::function<bool(long long)> ready_;
  std::function<std::string(long long)> missing_;
  /// Atomic: a delivering thread reads it in the wait predicate (ready_) while Run waits, and
  /// tests read it from their threads.
  std::atomic<long long> period_{0};
  Outcome outcome_ = Outcome::kRunning;
  long long end_period_ = -1;
  std::string failure_;
  bool resends_ = false;                            ///< LockstepResends on this agent's bus
  std::chrono::steady_clock::time_point moved_;     ///< when the period last moved
  std::chrono::steady_clock::time_point resent_{};  ///< the last resend
  std::chrono::steady_clock::duration typical_{0};  ///< a period's typical duration (Moved)
  std::array<std::int64_t, 32> recent_ns_{};        ///< the last periods' durations
  std::size_t recent_next_ = 0;
  std::atomic<long long> resends_count_{0};  ///< atomic: read by other threads (tests)
  long long resends_in_period_ = 0;          ///< resends since the period last moved
  long long seen_ = -1;                      ///< the period at the last progress report
  std::chrono::steady_clock::time_point last_progress_;
  std::chrono::steady_clock::time_point next_report_;
};

/// Takes the sample of period `k` from a lock-step queue (call under the bus lock): drops older
/// ones, leaves newer ones. Returns false if the period-k sample has not arrived yet. Where
/// lock-step is repaired by resending (LockstepResends), a queue may hold copies, and a copy of
/// period k behind a sample of k + 1: the first sample of period k is taken wherever it is, and
/// its copies are dropped with it.
template <typename T>
bool TakePeriod(Reader<T>& r, long long k, T* out) {
  while (!r.empty() && r.front().sample.step() < k) r.PopFront();
  if (r.empty()) return false;
  if (r.front().sample.step() == k && (r.size() == 1 || r[1].sample.step() > k)) {  // in order, no copy
    *out = r.front().sample;
    r.PopFront();
    return true;
  }
  bool taken = false;
  r.RemoveIf([&](const Received<T>& m) {
    if (m.sample.step() > k) return false;
    if (m.sample.step() == k && !taken) {
      *out = m.sample;
      taken = true;
    }
    return true;
  });
  return taken;
}

/// Whether the sample of period k is queued (read only: a WaitUntil predicate may call it).
template <typename T>
bool HasPeriod(const Reader<T>& r, long long k) {
  return r.Any([k](const Received<T>& m) { return m.sample.step() == k; });
}

/// Absolute deadlines of a monotonic clock from a common start time announced on the wall
/// clock: deadline_k = t0 + (k + phase) h. Each process wakes at its phase and then waits, up
/// to its input window, for the samples of period k (docs/processes.md has the schedule).
class PeriodicClock {
 public:
  PeriodicClock(std::int64_t t0_wall_ns, double h, double phase);
  /// Sleeps until deadline k (clock_nanosleep, TIMER_ABSTIME); returns the wake lateness in us.
  double SleepUntil(long long k);
  /// Microseconds since deadline k.
  [[nodiscard]] double SinceDeadlineUs(long long k) const;
  /// The instant t0 + (k + fraction) h on std::chrono::steady_clock (CLOCK_MONOTONIC).
  [[nodiscard]] std::chrono::steady_clock::time_point At(long long k, double fraction) const;

 private:
  std::int64_t t0_mono_ns_ = 0;
  double h_ns_ = 0.0;
  double phase_ = 0.0;
};

/// SCHED_FIFO priorities of a real-time process: the loop thread above Fast DDS's threads.
constexpr int kLoopThreadPriority = 60;
constexpr int kDdsThreadPriority = 50;
/// Asks for SCHED_FIFO (kDdsThreadPriority, inherited by threads created afterwards) and locked
/// memory when requested. Call before creating the bus.
Scheduling RequestRealtimePriority(bool requested);
/// Raises the calling thread to kLoopThreadPriority if the process got SCHED_FIFO.
void RaiseLoopPriority();

/// A held real-time input: the newest sample so far, when it was sent and when it arrived
/// (Received).
template <typename T>
struct Held {
  T sample;
  std::int64_t source_ns = 0;
  bool valid = false;
  std::int64_t arrived_ns = 0;
};

/// One real-time input: its reader, the sample held from it (zero-order hold) and the sender it
/// must come from. Every queued sample a period looks at is checked with Plausible (translate.h,
/// no allocation): one that fails is dropped and counted (the first rejection of each input is
/// logged with Check's reason), so a forged sample can neither reach the laws nor displace a
/// genuine one.
template <typename T>
struct RealtimeInput {
  RealtimeInput(Reader<T>* r, std::string name, int expected_agent, const PlausibleLimits& l = kAnyFinite)
      : reader(r), topic(std::move(name)), agent(expected_agent), limits(l) {}
  Reader<T>* reader = nullptr;
  std::string topic;
  int agent = 0;  ///< the agent whose samples this input takes
  PlausibleLimits limits;
  Held<T> held;
  Held<T> previous;  ///< the sample held before `held` (an earlier period), for its rate of change
  long long rejected = 0;
  long long transit_counted = -1;  ///< the period of the last held sample whose transit was counted

  /// True when the held sample, or a queued one that passes the check, is of period k or
  /// newer. Read only, allocation-free: a WaitUntil predicate (call under the bus lock).
  bool Fresh(long long k) const {
    if (held.valid && held.sample.step() >= k) return true;
    return reader->Any(
        [&](const Received<T>& m) { return m.sample.step() >= k && Plausible(m.sample, agent, limits); });
  }
  /// True when the held sample, or a queued one that passes the check, is of period k itself:
  /// the plant's controls, for which a later period's control is no substitute. With a control
  /// lead those of the next D periods are queued already, and "k or newer" would end the
  /// plant's wait before the control of period k came (13 % of a 100 Hz run's periods held an
  /// older control that arrived in time). Read only, allocation-free, under the bus lock.
  bool Arrived(long long k) const {
    if (held.valid && held.sample.step() == k) return true;
    return reader->Any(
        [&](const Received<T>& m) { return m.sample.step() == k && Plausible(m.sample, agent, limits); });
  }
  /// Holds the newest queued sample of period <= k that passes the check; samples of later
  /// periods stay queued for their own period (a neighbour that already ran period k sent its
  /// estimate of k+1), so a period uses the samples the sampled-data semantics give it
  /// whenever they arrived in time. `taken(received)` sees every sample taken that passed the
  /// check, the held one or not (the plant times each control's arrival). Call under the bus lock.
  template <typename Taken = void (*)(const Received<T>&)>
  void Take(
      long long k, Taken taken = [](const Received<T>&) {}) {
    Held<T> best;
    reader->RemoveIf([&](const Received<T>& m) {
      if (m.sample.step() > k) return false;  // stays for its own period
      if (!Plausible(m.sample, agent, limits)) {
        if (rejected++ == 0)
          spdlog::warn("real time: rejected a sample on {}: {}", topic, Check(m.sample, agent, limits).value_or("?"));
        return true;
      }
      taken(m);
      if (!best.valid || m.sample.step() >= best.sample.step()) best = {m.sample, m.source_ns, true, m.arrived_ns};
      return true;
    });
    if (!best.valid || (held.valid && best.sample.step() < held.sample.step())) return;
    if (held.valid && held.sample.step() < best.sample.step()) previous = held;
    held = best;
  }
};

}  // namespace ftc::bus
