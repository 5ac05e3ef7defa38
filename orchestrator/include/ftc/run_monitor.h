#pragma once
// `ftc run`, part 2 of 4 (plan, supervise, collect, report): the supervisor's decisions. A
// state machine fed with what the orchestrator observes (status reports, processes that
// ended, the time) that says when to start the run and when, and why, it is over: discovery
// timed out, a process failed, died or went silent past the stall timeout, or every process
// is done. It does no I/O and reads no clock of its own, so every decision is unit-tested
// with synthetic times (orchestrator/tests/run_monitor_test.cc).

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ftc/dds/translate.h"
#include "ftc/graph.h"

namespace ftc {

/// One status report of an agent (the orchestrator's translation of ftc_msgs::AgentStatus).
struct StatusReport {
  int agent = 0;  ///< 0 leader, 1..N followers, N+1 plant
  bus::AgentState state = bus::AgentState::kStarting;
  long long step = -1;
  long long pid = 0;
  std::string message;
  double clock_offset_s = 0.0;
  long long foreign = 0;     ///< samples the agent dropped as foreign so far
  std::string foreign_from;  ///< the first of them, "GUID on topic"
  std::string version;       ///< READY: the agent's build (BuildVersion())
};

/// What the supervisor knows of one agent.
struct AgentView {
  std::string name;
  bus::AgentState state = bus::AgentState::kStarting;
  long long step = -1;
  long long pid = 0;
  std::string message;
  double clock_offset_s = 0.0;
  bool seen = false;
  std::chrono::steady_clock::time_point last_seen{};
  long long foreign = 0;
  std::string foreign_from;
  bool lost = false;    ///< the run goes on without it (--on-agent-loss continue)
  std::string version;  ///< its build, from READY
  std::string host;     ///< where it runs, for messages ("this machine" without an inventory)
};

/// A follower the run went on without (--on-agent-loss continue).
struct LostAgent {
  int agent = 0;        ///< 1..N
  long long step = -1;  ///< the last period it reported
  std::string reason;   ///< why: it died, failed or went silent
};

/// Real time's liveness window: 50 periods at `rate_hz`, at least 0.5 s (a running process
/// reports every 0.1 s), at most `stall_timeout_s`.
double LivenessWindow(double rate_hz, double stall_timeout_s);

class RunMonitor {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Phase { kDiscovering, kRunning, kEnded };
  enum class Action { kWait, kStart, kEnd };

  /// n followers, `steps` periods to run; the timeouts in seconds; `launched`: when the
  /// processes were started.
  RunMonitor(int n, long long steps, double discovery_timeout_s, double stall_timeout_s, Clock::time_point launched);

  /// A status report received at `now`. Reports of agents outside 0..N+1 are ignored.
  void OnStatus(const StatusReport& r, Clock::time_point now);
  /// Agent `agent`'s process ended by itself, `how` ("exited with code 7", "killed by signal 9").
  /// `host`: the agent host (ftc-agents) it ran in, whose log it wrote; empty: its own process.
  void OnExit(int agent, long long pid, const std::string& how, const std::string& host = "");
  /// SIGINT/SIGTERM.
  void OnInterrupt();
  /// --on-agent-loss continue: once running, a follower that dies, fails or goes silent is
  /// lost, not the end of the run, as long as every other follower still has a path to the
  /// leader without the lost ones in every phase of the graph still to come (`phases`:
  /// BuildScheduleModels, one for a fixed graph; `phase_at(k)`: the phase in force in period
  /// k; RemainingGraph). The leader and the plant are never lost: without them there is no run.
  void ContinueWithout(std::vector<GraphModel> phases, std::function<std::size_t(long long)> phase_at) {
    survivable_ = std::move(phases);
    phase_at_ = std::move(phase_at);
  }
  /// `state(a)`: the scheduler state of agent a's process as /proc shows it ('R', 'S', 'T' for
  /// stopped, ...; '?' when unknown, as for a remote one). A process silent for `seconds` (the
  /// liveness window) that the kernel shows stopped is named frozen at once; one that still
  /// runs (an overloaded machine starves it) is named only at the stall timeout, as hung.
  void SetLivenessWindow(double seconds, std::function<char(int)> state) {
    liveness_s_ = seconds;
    process_state_ = std::move(state);
  }
  /// Something else that ends the run (the first cause is kept).
  void Abort(std::string why) { Fail(std::move(why)); }
  /// Every agent must run this build: START waits for every READY, and a READY from another
  /// build fails the run, naming each such agent, its host and its build. hosts[a] names agent
  /// a's host.
  void ExpectVersion(std::string version, const std::vector<std::string>& hosts);
  /// Decides at `now`; `peers_matched`: the orchestrator's run-control writer and status reader
  /// matched every process. kStart once, when every process is READY; kEnd when the run is
  /// over (failure() is empty when it completed).
  Action Tick(Clock::time_point now, bool peers_matched);

  [[nodiscard]] Phase phase() const { return phase_; }
  [[nodiscard]] const std::string& failure() const { return failure_; }
  [[nodiscard]] const std::vector<AgentView>& agents() const { return agents_; }
  /// Seconds from the launch to every process READY (0 before).
  [[nodiscard]] double discovery_seconds() const { return discovery_seconds_; }
  /// The last period every agent that is not lost reported (the run's progress), -1 before any.
  [[nodiscard]] long long min_step() const;
  /// The followers lost so far, in the order they were lost.
  [[nodiscard]] const std::vector<LostAgent>& lost() const { return lost_; }

 private:
  void Fail(std::string why);
  /// Loses agent `agent` for `why` when ContinueWithout allows it, or fails the run.
  void LoseOrFail(int agent, std::string why);
  Action Discovering(Clock::time_point now, bool peers_matched);
  Action Running(Clock::time_point now);
  /// What every agent but `silent` last said it waits for, as "; name: message" parts.
  [[nodiscard]] std::string WaitingBesides(const AgentView& silent) const;
  /// "" when every agent runs expected_version_ (or none is expected), else what differs.
  [[nodiscard]] std::string MixedVersions() const;

  int n_;
  long long steps_;
  double discovery_timeout_s_;
  double stall_timeout_s_;
  double liveness_s_;  ///< SetLivenessWindow
  std::function<char(int)> process_state_;
  Clock::time_point launched_;
  Clock::time_point last_change_;
  Phase phase_ = Phase::kDiscovering;
  std::string failure_;
  std::vector<AgentView> agents_;
  double discovery_seconds_ = 0.0;
  std::optional<std::vector<GraphModel>> survivable_;
  std::function<std::size_t(long long)> phase_at_;
  std::vector<LostAgent> lost_;
  std::string expected_version_;
};

}  // namespace ftc
