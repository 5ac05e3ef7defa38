#include "ftc/cli_checks.h"
#include "ftc/cli_enum.h"
#include "ftc/dds/node.h"
#include "ftc/dds/nodes.h"

#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "ftc/link_spec.h"
#include "ftc/scenario_yaml.h"
#include "ftc_version.h"

namespace ftc::bus {

CLI::Validator NetworkSpec() {
  return NetworkModel();
}

std::optional<MuteWindow> ParseMute(const std::string& text, bool with_agent) {
  if (text.empty()) return std::nullopt;
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t c = text.find(':'); c != std::string::npos; c = text.find(':', start = c + 1))
    parts.push_back(text.substr(start, c - start));
  parts.push_back(text.substr(start));
  const std::size_t want = with_agent ? 3 : 2;
  const std::string form = with_agent ? "I:FROM:TO" : "FROM:TO";
  if (parts.size() != want) throw std::invalid_argument("'" + text + "' is not " + form);
  auto number = [&](const std::string& p, const char* what) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(p, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != p.size() || p.empty() || !std::isfinite(v))
      throw std::invalid_argument(std::string(what) + " '" + p + "' in '" + text + "' is not a number (" + form + ")");
    return v;
  };
  MuteWindow w;
  std::size_t at = 0;
  if (with_agent) {
    const double i = number(parts[at++], "I");
    if (i != std::floor(i) || i < 1 || i > kMaxFollowers)
      throw std::invalid_argument("I '" + parts[0] + "' in '" + text + "' is not a follower index");
    w.agent = static_cast<int>(i);
  }
  w.from_s = number(parts[at++], "FROM");
  w.to_s = number(parts[at], "TO");
  if (w.from_s < 0.0 || !(w.from_s < w.to_s))
    throw std::invalid_argument("'" + text + "': FROM must be >= 0 and below TO (" + form + ", seconds)");
  return w;
}

bool MuteNamesAgent(const std::string& text) {
  return std::count(text.begin(), text.end(), ':') == 2;
}

CLI::Validator MuteSpec(bool with_agent) {
  return CLI::Validator(
      [with_agent](const std::string& text) {
        try {
          ParseMute(text, with_agent);
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
        return std::string();
      },
      with_agent ? "I:FROM:TO" : "FROM:TO");
}

void AddNodeOptions(CLI::App& app, NodeOptions& o) {
  const std::string& about = app.get_description();  // "ftc-leader: ..."
  app.set_version_flag("--version", about.substr(0, about.find(':')) + " " + FTC_BUILD_VERSION);
  AddLogOptions(app, o.log);
  app.add_option("--run-dir", o.run_dir, "run directory (scenario.yaml, records/)")->required();
  AddEnumOption(app, "--mode", o.mode, "how periods are paced");
  app.add_option("--domain", o.bus.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--partition", o.bus.partition, "DDS partition (the run id)");
  AddEnumOption(app, "--discovery", o.bus.discovery, "how participants find each other", {Discovery::kAuto});
  app.add_option("--interface", o.bus.interfaces, "UDP interface whitelist (repeatable)");
  app.add_option("--peer", o.bus.initial_peers, "initial peer ADDR[:PORT] (repeatable)");
  app.add_option("--discovery-server", o.bus.discovery_server, "Discovery Server ADDR[:PORT]");
  app.add_option("--heartbeat-period", o.bus.heartbeat_period_s,
                 "reliable writers' heartbeat [s] (default 0.1 on loopback, 0.02 otherwise)")
      ->check(Positive("seconds"));
  app.add_option("--max-participants", o.bus.max_participants, "participants per host probed by unicast discovery")
      ->check(CLI::Range(1, 512));
  app.add_option("--discovery-timeout", o.discovery_timeout_s, "seconds to wait for every peer")
      ->check(Positive("seconds"));
  app.add_option("--input-timeout", o.input_timeout_s, "lock-step: seconds an input may be missing")
      ->check(Positive("seconds"));
  app.add_option("--rate", o.rate_hz, "real time: loop rate [Hz]")->check(CLI::Range(1.0, 100000.0));
  app.add_option("--stale-after", o.stale_after_s, "real time: sample age that counts as missing [s]")
      ->check(Positive("seconds"));
  app.add_option("--control-lead", o.control_lead, "real time: compute each control this many periods ahead")
      ->check(CLI::Range(0, 6));
  app.add_flag("--realtime-priority", o.realtime_priority, "real time: ask for SCHED_FIFO and locked memory");
  app.add_option_function<std::string>(
         "--network", [&o](const std::string& spec) { o.bus.network = ParseLinkModel(spec); },
         "network model: loss=FRACTION,seed=N (datagrams lost on send; docs/dds.md)")
      ->check(NetworkSpec());
  AddEnumOption(app, "--transport", o.bus.transport,
                "shm: shared memory carries the data between the processes of this machine (UDP on 127.0.0.1 "
                "beside it); needs --discovery loopback or server",
                {Transport::kAuto});
  AddEnumOption(app, "--naming", o.bus.naming, "DDS topic and type names (ROS 2's: rt/ftc/..., no partition)");
  app.add_option("--secure", o.bus.security_dir,
                 "DDS Security directory from `ftc security init` (authentication, access control, encryption)");
  app.add_option_function<std::string>(
         "--mute-estimate",
         [&o](const std::string& text) {
           const auto w = ParseMute(text, MuteNamesAgent(text));
           o.mute_agent = w->agent;
           o.mute_from_s = w->from_s;
           o.mute_to_s = w->to_s;
         },
         "follower, real time, fault injection: send no estimate over [FROM, TO) s; I:FROM:TO in an agent "
         "host: follower I")
      ->check(CLI::Validator([](std::string& text) { return MuteSpec(MuteNamesAgent(text))(text); }, "[I:]FROM:TO"));
  app.add_option("--control-writer", o.control_writer,
                 "GUID of the orchestrator's run-control writer: START/STOP from any other writer are ignored");
  app.add_option_function<std::string>(
      "--run-key",
      [&o](const std::string& source) {
        std::string why;
        o.run_key = ReadRunKey(source, &why);
        if (!o.run_key) throw CLI::ValidationError("--run-key", why);
      },
      "- (stdin) or a file: the run key that signs statuses and authenticates START/STOP (docs/security.md)");
}

Scenario LoadRunScenario(const NodeOptions& o) {
  return LoadScenarioFile(o.run_dir + "/scenario.yaml");
}

std::vector<Scenario> AxisScenarios(const Scenario& s) {
  std::vector<Scenario> axes;
  axes.reserve(static_cast<std::size_t>(s.dimension()));
  for (int a = 0; a < s.dimension(); ++a) axes.push_back(AxisScenario(s, a));
  return axes;
}

NodeRuntime::NodeRuntime(const NodeOptions& o, int agent, std::string name, int n_agents, const SharedBus* shared)
    : options_(o),
      agent_(agent),
      name_(std::move(name)),
      progress_interval_(std::chrono::milliseconds(o.mode == Mode::kRealtime ? 100 : 250)) {
  if (shared != nullptr) {
    bus_ = shared->bus;
    owns_bus_ = false;
    scheduling_ = shared->scheduling;
  } else {
    // Before the participant exists, so that Fast DDS's receive and event threads inherit the
    // policy: a SCHED_FIFO loop fed by normal-priority receive threads gets its samples late.
    if (o.mode == Mode::kRealtime) scheduling_ = RequestRealtimePriority(o.realtime_priority);
    BusOptions bo = o.bus;
    bo.name = name_;
    bus_ = std::make_shared<Bus>(bo);
    // The loop preempts the DDS threads it created: its wake-up is never queued behind them.
    if (o.mode == Mode::kRealtime) RaiseLoopPriority();
  }
  status_ = bus_->MakeWriter<ftc_msgs::AgentStatus>(kStatusTopic, Qos::kStatus, n_agents + 1);
  control_ = bus_->MakeReader<ftc_msgs::RunControl>(kRunControlTopic, Qos::kCommand);
  if (!o.control_writer.empty()) {
    const auto id = ParseWriterId(o.control_writer);
    if (!id) throw std::runtime_error("--control-writer: not a writer GUID: '" + o.control_writer + "'");
    auto lock = bus_->Lock();
    control_->ExpectWriter(*id);  // a forged START/STOP is foreign from the first sample on
  }
  {
    // Checked on arrival: a flood of forged commands never pushes the genuine START out.
    auto lock = bus_->Lock();
    control_->SetAdmission([this](const ftc_msgs::RunControl& c, const WriterId&) { return Genuine(c); });
  }
  Report(AgentState::kStarting, -1, "discovering peers");
}

std::vector<ReaderBase*> NodeRuntime::Readers() const {
  std::vector<ReaderBase*> all = readers_;
  all.push_back(control_.get());
  return all;
}

void NodeRuntime::ShutdownOwnBus() {
  if (owns_bus_) bus_->Shutdown();
}

NodeRuntime::~NodeRuntime() = default;

std::string NodeRuntime::RecordPath() const {
  return options_.run_dir + "/records/" + name_ + ".bin";
}

void NodeRuntime::Report(AgentState s, long long step, const std::string& message) {
  state_ = s;
  ftc_msgs::AgentStatus m;
  m.agent(static_cast<std::uint32_t>(agent_));
  m.state(static_cast<std::uint32_t>(s));
  m.step(step);
  m.pid(static_cast<long long>(::getpid()));
  m.stamp_ns(WallClockNs());
  m.clock_offset_s(clock_offset_s_);
  m.message(message);
  m.seq(++status_seq_);
  if (s == AgentState::kReady) {
    // The data topics' writers; the status topic has one writer per agent, which the
    // orchestrator tells apart by their reports (orchestrator/include/ftc/status_gate.h).
    WriterTable mine;
    for (const auto& [topic, w] : writers_) mine[topic] = w->Id();
    m.writers(FormatWriterTable(mine));
    m.version(FTC_BUILD_VERSION);
  }
  {
    const auto [count, from] = bus_->Foreign(Readers());
    m.foreign(static_cast<long long>(count));  // forged commands among them (Genuine)
    m.foreign_from(from);
  }
  if (options_.run_key) Sign(*options_.run_key, m);
  std::string why;
  if (!status_->Write(m, &why)) spdlog::warn("{}: status not sent: {}", name_, why);
  last_progress_ = std::chrono::steady_clock::now();
}

void NodeRuntime::Progress(long long step) {
  const auto now = std::chrono::steady_clock::now();
  // Real time: every 0.1 s, so that a frozen process is named within its liveness window
  // (orchestrator run_monitor.h LivenessWindow, 0.5 s at least); lock-step every 0.25 s.
  if (now - last_progress_ < progress_interval_) return;
  Report(AgentState::kRunning, step);
}

bool NodeRuntime::StopRequested() {
  if (g_stop_requested.load()) return true;
  if (stop_command_) return true;
  auto lock = bus_->Lock();
  while (!control_->empty()) {
    const auto& c = control_->front().sample;  // genuine: checked on arrival (Genuine)
    if (c.command() == static_cast<unsigned>(Command::kStop)) stop_command_ = true;
    control_->PopFront();
  }
  return stop_command_;
}

bool NodeRuntime::Genuine(const ftc_msgs::RunControl& c) {
  if (options_.run_key && (!Authentic(*options_.run_key, c) || c.seq() <= control_seq_)) {
    return false;  // counted as foreign by the reader; no log line here: a delivery thread
  }
  control_seq_ = std::max<long long>(control_seq_, c.seq());
  return true;
}

bool NodeRuntime::WaitMatched(const std::vector<Expectation>& e) {
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(options_.discovery_timeout_s));
  auto missing = [&] {
    std::string m;
    for (const auto& x : e) {
      const int got = x.matched();
      if (got < x.expected)
        m += (m.empty() ? "" : "; ") + x.what + " (" + std::to_string(got) + "/" + std::to_string(x.expected) + ")";
    }
    return m;
  };
  auto last_report = start;
  for (;;) {
    const std::string m = missing();
    if (m.empty()) break;
    const auto now = std::chrono::steady_clock::now();
    if (g_stop_requested.load()) {
      Report(AgentState::kStopped, -1, "stopped while discovering");
      return false;
    }
    if (now > deadline) {
      const std::string msg =
          "discovery timed out after " + std::to_string(options_.discovery_timeout_s) + " s; unmatched: " + m;
      spdlog::error("{}: {}", name_, msg);
      Finish(AgentState::kFailed, -1, msg, 2.0);
      return false;
    }
    if (now - last_report > std::chrono::seconds(1)) {
      Report(AgentState::kStarting, -1, "waiting for " + m);
      last_report = now;
    }
    bus_->WaitUntil(std::min(deadline, now + std::chrono::milliseconds(50)), [] { return false; });
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("{}: every peer matched after {:.3f} s", name_, took);
  Report(AgentState::kReady, -1, "matched in " + std::to_string(took) + " s");
  return true;
}

bool NodeRuntime::ApplyWriterTable(const std::string& text) {
  if (text.empty()) return true;  // an orchestrator that sends no table (agents run by hand)
  const auto table = ParseWriterTable(text);
  std::string problem;
  if (!table) {
    problem = "START carried a malformed writer table";
  } else {
    for (const auto& topic : bus_->ExpectWriters(*table, Readers())) {
      if (topic != kRunControlTopic) problem += (problem.empty() ? "START names no writer for " : ", ") + topic;
    }
  }
  if (problem.empty()) return true;
  spdlog::error("{}: {}", name_, problem);
  Finish(AgentState::kFailed, -1, problem, 2.0);
  return false;
}

bool NodeRuntime::WaitStart(std::int64_t* t0_ns) {
  // READY again every second until START: one READY lost (a peer's history overwritten, a
  // restarted orchestrator reader) would otherwise leave the run waiting for it forever.
  const std::string ready_message = "ready; waiting for START";
  auto last_ready = std::chrono::steady_clock::now();
  for (;;) {
    if (g_stop_requested.load()) return false;
    if (std::chrono::steady_clock::now() - last_ready > std::chrono::seconds(1)) {
      Report(AgentState::kReady, -1, ready_message);
      last_ready = std::chrono::steady_clock::now();
    }
    bool started = false;
    std::string table;
    // The predicate only looks (bus.h's contract); the commands are taken under the lock after.
    bus_->WaitUntil(
        std::chrono::steady_clock::now() + std::chrono::milliseconds(100), [&] { return !control_->empty(); },
        control_.get());
    {
      auto lock = bus_->Lock();
      while (!control_->empty()) {
        const auto& c = control_->front();
        // Genuine: a forged or replayed command was dropped on arrival (and counted).
        if (c.sample.command() == static_cast<unsigned>(Command::kStart)) {
          started = true;
          if (t0_ns != nullptr) *t0_ns = c.sample.t0_ns();
          table = c.sample.writers();
          // Offset of this host's clock to the announcement (when it was sent) for the run report.
          clock_offset_s_ = static_cast<double>(c.source_ns - WallClockNs()) * 1e-9;
        } else if (c.sample.command() == static_cast<unsigned>(Command::kStop)) {
          stop_command_ = true;
        }
        control_->PopFront();
      }
    }
    if (stop_command_) return false;
    if (started) {
      if (!ApplyWriterTable(table)) return false;
      Report(AgentState::kRunning, -1);
      return true;
    }
  }
}

LockstepDriver::LockstepDriver(NodeRuntime& rt, std::function<bool()> step, std::function<bool(long long)> ready,
                               std::function<std::string(long long)> missing)
    : rt_(rt),
      step_(std::move(step)),
      ready_(std::move(ready)),
      missing_(std::move(missing)),
      resends_(LockstepResends(rt.bus().options())),
      moved_(std::chrono::steady_clock::now()) {}

void LockstepDriver::Resend() {
  rt_.ResendWriters();
  resent_ = std::chrono::steady_clock::now();
  ++resends_count_;
  ++resends_in_period_;
}

void LockstepDriver::Moved() {
  const auto now = std::chrono::steady_clock::now();
  const auto took = now - moved_;
  moved_ = now;
  resends_in_period_ = 0;
  // The shortest of the last recent_ns_.size(): a lost sample only ever lengthens a period, so
  // the shortest is a period as this machine runs them, even when most of them waited for a
  // repair (10 % loss), and it grows when the machine is slow in every period (large N).
  recent_ns_[recent_next_] = std::chrono::duration_cast<std::chrono::nanoseconds>(took).count();
  recent_next_ = (recent_next_ + 1) % recent_ns_.size();
  typical_ = std::chrono::nanoseconds(*std::min_element(recent_ns_.begin(), recent_ns_.end()));
}

std::chrono::steady_clock::duration LockstepDriver::ResendAfter() const {
  // A period a few times longer than the typical one waits for a lost sample; a machine that is
  // merely busy (periods of 0.4 ms where 0.3 is usual) must not resend, or its resends slow it
  // further (docs/dds.md, "Loss": a fixed 0.5 ms resent in about every third period of a
  // lossless run on a loaded VM).
  const double typical_s = std::chrono::duration<double>(typical_).count();
  const double after_s = std::clamp(kLockstepResendTypical * typical_s, kLockstepResendS, kLockstepResendMaxS);
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(after_s));
}

std::chrono::steady_clock::time_point LockstepDriver::ResendDue() const {
  if (resent_ <= moved_) return moved_ + ResendAfter();
  return resent_ + LockstepResendWait(ResendAfter(), resends_in_period_);
}

std::chrono::steady_clock::time_point LockstepDriver::NextWake(
    std::chrono::steady_clock::time_point next_report) const {
  const auto soon = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  return std::min({next_report, soon, resends_ ? ResendDue() : soon});
}

bool LockstepDriver::Done(long long last) {
  end_period_ = last;
  outcome_ = Outcome::kDone;
  return false;
}

bool LockstepDriver::Fail(long long period, std::string message) {
  end_period_ = period;
  failure_ = std::move(message);
  outcome_ = Outcome::kFailed;
  return false;
}

void LockstepDriver::StepReady() {
  while (outcome_ == Outcome::kRunning && step_()) {
  }
}

std::optional<int> LockstepDriver::Ended() {
  if (outcome_ == Outcome::kRunning) return std::nullopt;
  if (resends_ && resends_count_ > 0)
    spdlog::info("{}: wrote its last samples again {} times (a period waited {:.2f} ms at the end)", rt_.name(),
                 resends_count_.load(), std::chrono::duration<double, std::milli>(ResendAfter()).count());
  if (outcome_ == Outcome::kDone) {
    rt_.Finish(AgentState::kDone, end_period_, "");
    return kExitDone;
  }
  rt_.Finish(AgentState::kFailed, end_period_, failure_);
  return kExitFailed;
}

std::optional<int> LockstepDriver::Watch(std::chrono::steady_clock::time_point now) {
  const long long k = period_.load();
  if (k != seen_) {
    seen_ = k;
    last_progress_ = now;
    next_report_ = now + std::chrono::seconds(1);
    rt_.Progress(k - 1);
    return std::nullopt;
  }
  const double timeout_s = rt_.options().input_timeout_s;
  const bool timed_out = now - last_progress_ >= std::chrono::duration<double>(timeout_s);
  if (!timed_out && now < next_report_) return std::nullopt;
  std::string what;
  {
    auto lock = rt_.bus().Lock();
    what = missing_(k);
  }
  if (timed_out) {
    rt_.Finish(
        AgentState::kFailed, k - 1,
        "no input from " + what + " for period " + std::to_string(k) + " within " + std::to_string(timeout_s) + " s");
    return kExitFailed;
  }
  rt_.Report(AgentState::kRunning, k - 1, "waiting for " + what + " of period " + std::to_string(k));
  next_report_ = now + std::chrono::seconds(1);
  return std::nullopt;
}

int LockstepDriver::Run() {
  if (resends_) rt_.SetLingerRepair([this] { Resend(); }, 2 * kLockstepResendS);
  last_progress_ = std::chrono::steady_clock::now();
  next_report_ = last_progress_ + std::chrono::seconds(1);
  for (;;) {
    StepReady();
    if (auto code = Ended()) return *code;
    if (rt_.StopRequested()) {
      const long long at = period_.load();
      rt_.Report(AgentState::kStopped, at - 1, "stopped at period " + std::to_string(at));
      return kExitStopped;
    }
    if (auto code = Watch(std::chrono::steady_clock::now())) return *code;
    // Where lock-step is repaired by resending: a period that has waited ResendAfter() since
    // it last moved (or since the last resend) writes this agent's last samples again.
    // Every agent of a stalled run waits, so the writer of the lost sample resends it too.
    if (resends_ && std::chrono::steady_clock::now() >= ResendDue()) Resend();
    // A delivery evaluates this under the bus mutex and wakes this thread only once it holds:
    // the period's inputs are all there, or run control (STOP) came.
    rt_.bus().WaitUntil(NextWake(next_report_),
                        [this] { return g_stop_requested.load() || rt_.ControlPending() || ready_(period_.load()); });
  }
}

void NodeRuntime::Finish(AgentState s, long long step, const std::string& message, double linger_s) {
  if (const auto [sent, lost] = bus_->NetworkLosses(); sent > 0)
    spdlog::info("{}: the network model lost {} of {} datagrams sent ({:.2f} %) and delayed {}", name_, lost, sent,
                 100.0 * static_cast<double>(lost) / static_cast<double>(sent), bus_->NetworkDelayed());
  Report(s, step, message);
  Linger(linger_s);
}

void NodeRuntime::Linger(double linger_s) {
  using clock = std::chrono::steady_clock;
  const auto seconds = [](double s) {
    return std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(s));
  };
  const auto deadline = clock::now() + seconds(linger_s);
  const auto check = seconds(0.05);  // a signal's stop request is seen within this
  // The repair (SetLingerRepair) runs at once, then after period_s, each wait twice the one
  // before up to 2^kLockstepResendDoublings times it (LockstepResendWait), as a waiting period's
  // resends do: a neighbour that lacks the last sample soon has it, and an agent that lingers
  // long does not resend every millisecond.
  auto next_repair = clock::now();
  long long repairs = 0;
  while (clock::now() < deadline) {
    if (StopRequested()) break;
    if (linger_repair_ && clock::now() >= next_repair) {
      linger_repair_();
      next_repair = clock::now() + LockstepResendWait(seconds(linger_repair_s_), repairs++);
    }
    const auto wake = linger_repair_ ? std::min(clock::now() + check, next_repair) : clock::now() + check;
    bus_->WaitUntil(
        wake, [&] { return !control_->empty(); }, control_.get());
  }
}

void NodeRuntime::SetLingerRepair(std::function<void()> repair, double period_s) {
  linger_repair_ = std::move(repair);
  linger_repair_s_ = period_s;
}

int NodeRuntime::ResendWriters() {
  int sent = 0;
  for (auto& [topic, w] : writers_) sent += w->Resend();
  return sent;
}

namespace {
std::int64_t ClockNs(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}
}  // namespace

PeriodicClock::PeriodicClock(std::int64_t t0_wall_ns, double h, double phase) : h_ns_(h * 1e9), phase_(phase) {
  t0_mono_ns_ = ClockNs(CLOCK_MONOTONIC) + (t0_wall_ns - ClockNs(CLOCK_REALTIME));
}

double PeriodicClock::SleepUntil(long long k) {
  const auto deadline = t0_mono_ns_ + static_cast<std::int64_t>((static_cast<double>(k) + phase_) * h_ns_);
  timespec ts{};
  ts.tv_sec = deadline / 1000000000LL;
  ts.tv_nsec = deadline % 1000000000LL;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (g_stop_requested.load()) break;
  }
  return static_cast<double>(ClockNs(CLOCK_MONOTONIC) - deadline) * 1e-3;
}

std::chrono::steady_clock::time_point PeriodicClock::At(long long k, double fraction) const {
  const auto ns = t0_mono_ns_ + static_cast<std::int64_t>((static_cast<double>(k) + fraction) * h_ns_);
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns));
}

double PeriodicClock::SinceDeadlineUs(long long k) const {
  const auto deadline = t0_mono_ns_ + static_cast<std::int64_t>((static_cast<double>(k) + phase_) * h_ns_);
  return static_cast<double>(ClockNs(CLOCK_MONOTONIC) - deadline) * 1e-3;
}

Scheduling RequestRealtimePriority(bool requested) {
  // Timers of normal threads fire up to 50 us late by default (timer slack); 1 ns makes the
  // periodic wake-ups as punctual as the scheduler allows, at no cost.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  if (!requested) return {"normal", "normal scheduling (SCHED_OTHER); --no-realtime-priority given"};
  sched_param sp{};
  sp.sched_priority = kDdsThreadPriority;
  Scheduling s;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    s = {"fifo", "SCHED_FIFO (loop " + std::to_string(kLoopThreadPriority) + ", DDS threads " +
                     std::to_string(kDdsThreadPriority) + ")"};
  } else {
    s = {"refused", std::string("SCHED_FIFO refused (") + std::strerror(errno) + "), running with normal scheduling"};
    spdlog::warn("{}", s.note);
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    s.note += ", memory locked";
  } else {
    s.note += std::string(", mlockall refused (") + std::strerror(errno) + ")";
    spdlog::warn("mlockall refused: {}", std::strerror(errno));
  }
  return s;
}

void RaiseLoopPriority() {
  if (sched_getscheduler(0) != SCHED_FIFO) return;
  sched_param sp{};
  sp.sched_priority = kLoopThreadPriority;
  sched_setscheduler(0, SCHED_FIFO, &sp);  // this thread only (Linux: pid 0 = the caller)
}

}  // namespace ftc::bus
