#pragma once
// `ftc run`, part 4 of 4 (plan, supervise, collect, report): the summary. Adds what only a
// distributed run has to summary.json (where each process ran, how it ended, its last status,
// the real-time loop statistics and the worst process's figures) and formats what `ftc run`
// prints. Pure: JSON and plain values in, JSON and text out.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/launch_plan.h"
#include "ftc/run_monitor.h"

namespace ftc {

/// How one process ended, for summary.json's "processes".
struct ProcessFacts {
  std::string name;
  long long pid = 0;
  std::string host;  ///< "hostname", or "h2 (10.0.0.2, ssh)" with an inventory
  std::string exit;  ///< ChildProcess::ExitDescription()
  std::string last_state;
  long long last_period = -1;
  std::string last_message;
  double clock_offset_s = 0.0;
  long long foreign = 0;     ///< samples it dropped because a writer outside the run sent them
  std::string foreign_from;  ///< the first of them, "GUID on topic"
};

/// What a distributed run adds to `ftc simulate`'s summary.
struct DistributedFacts {
  Mode mode = Mode::kLockstep;
  int domain = 0;
  std::string partition;
  Discovery discovery = Discovery::kLoopback;
  Transport transport = Transport::kUdp;  ///< what carried the agents' data (BusOptions::transport)
  std::string hosts;                      ///< the inventory file, or empty
  std::string security;                   ///< the DDS Security directory of a secure run, or empty
  double discovery_seconds = 0.0;
  double run_seconds = 0.0;
  long long periods = 0;
  double rate_hz = 0.0;  ///< real time
  int control_lead = 0;  ///< real time: D, controls computed D periods ahead (--control-lead)
  bool realtime_priority = false;
  int followers = 0;
  std::vector<ProcessFacts> processes;
  nlohmann::json loops = nlohmann::json::object();  ///< ReadLoopStats: name -> loop.json
  long long foreign_status = 0;                     ///< status samples the orchestrator rejected (StatusGate)
  std::string foreign_status_from;                  ///< the first of them
  std::vector<LostAgent> lost;                      ///< followers the run went on without
  std::optional<RemainingGraph> remaining;          ///< the graph without them
  std::vector<Condition> remaining_conditions;      ///< Theorem 3's gain conditions on it
};

/// summary.json's "lost" (and run.json's): [{"name", "follower", "last_period", "reason"}].
nlohmann::json LostJson(const std::vector<LostAgent>& lost, int n);

/// More than this fraction of periods overran: the machine did not keep up with this many
/// agents at this rate, and the figures describe an overloaded system, not the protocol.
constexpr double kOverloadedRatio = 0.05;
/// ... and at least this many periods overran: a few slow start-up periods of a short run
/// (3 of 51 at 200 Hz, say) are no evidence of an overload.
constexpr long long kOverloadedMinOverruns = 10;

/// The process that overran the largest fraction of its periods (real time).
struct Overrun {
  double ratio = 0.0;
  long long overruns = 0;
  std::string process;
  /// Whether these figures describe an overloaded machine rather than the protocol.
  [[nodiscard]] bool Overloaded() const { return ratio > kOverloadedRatio && overruns >= kOverloadedMinOverruns; }
};
Overrun WorstOverrun(const DistributedFacts& f);

/// summary (BuildSummary's) with "distributed", "processes" and, in real time, "loop" added.
nlohmann::json AddDistributedFacts(nlohmann::json summary, const DistributedFacts& f);

/// The text `ftc run` prints on stdout: the settling table, in real time the loop table,
/// the scheduling line, an overload warning and the steady state, then the closing line.
std::string FormatRunReport(const nlohmann::json& summary, const DistributedFacts& f, const std::string& dir);

}  // namespace ftc
