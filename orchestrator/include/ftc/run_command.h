#pragma once
// `ftc run`: the orchestrator. Validates the scenario, computes the design, starts the leader,
// the N followers and the plant as separate processes, waits until every process has matched
// its peers, starts the run, shows progress, stops every process at the end or on Ctrl-C,
// a failure, a dead or hung process, and merges what each recorded into the same
// trajectory.csv and summary.json as `ftc simulate` (plus logs/, records/ and processes).

#include <optional>
#include <string>

#include "ftc/modes.h"
#include "ftc/scenario.h"

namespace CLI {
class App;
}

namespace ftc {

struct RunOptions {
  Mode mode = Mode::kLockstep;
  double rate_hz = 1000.0;                 ///< realtime loop rate; sets the period h = 1 / rate
  double heartbeat_period_s = 0.0;         ///< reliable writers' heartbeat [s]; 0: the bus's default by discovery
  double stale_after_s = 0.05;             ///< realtime: a sample older than this is missing (not used) [s]
  int domain = -1;                         ///< DDS domain; -1 = derived from the orchestrator's pid
  Discovery discovery = Discovery::kAuto;  ///< kAuto: ResolveDiscovery decides
  /// kAuto: ResolveTransport decides (BusOptions::transport): what carries the agents' data.
  Transport transport = Transport::kAuto;
  double discovery_timeout_s = 30.0;
  double stall_timeout_s = 20.0;  ///< no agent progresses this long => hung, stop the run
  std::string bin_dir;            ///< where ftc-leader/-follower/-plant are; default: beside ftc
  bool progress = true;           ///< progress line on the terminal
  bool quiet = false;             ///< --quiet: no results on stdout (summary.json has them)
  /// The agents' --log-level: set when ftc's own was given (--log-level, --quiet); else they
  /// inherit SPDLOG_LEVEL from the environment (a local or netns launch) or log at info.
  std::string log_level;
  bool realtime_priority = true;  ///< real time: ask for SCHED_FIFO (granted to root / CAP_SYS_NICE)
  std::string hosts;              ///< inventory file: agents on several hosts (deploy/README.md)
  std::string network;            ///< link model spec (loss=...,seed=...); empty: the network as it is
  std::string secure_dir;         ///< DDS Security directory (`ftc security init`); empty: the inventory's, or none
  AgentLossPolicy on_agent_loss = AgentLossPolicy::kStop;  ///< real time: go on without a lost follower
  /// builtin: ftc starts ftc-plant; external: a plant ftc does not start (a robot driver, a HIL
  /// bridge) takes its place and must match within --discovery-timeout (docs/plant-contract.md).
  PlantSource plant = PlantSource::kBuiltin;
  /// BusOptions::naming; kRos2 also takes the domain from ROS_DOMAIN_ID (default 0) unless
  /// --domain or the inventory gives one. Unset: the inventory's `dds.naming`, else kFtc.
  std::optional<Naming> naming;
  std::optional<int> control_lead_given;  ///< --control-lead as given: 0..6, or auto (nullopt)
  int control_lead = 0;                   ///< real time: controls computed this many periods ahead (ResolveControlLead)
  /// Fault injection, real time: "I:FROM:TO" makes follower I send no estimate over
  /// [FROM, TO) s, so that every link from I is cut (docs/switching.md, "Links lost at run time").
  std::string mute_estimate;
  /// Followers per process: 1 (the default) runs each agent in a process of its own; K > 1
  /// packs them K to a process (ftc-agents), the leader and the plant alone (docs/processes.md,
  /// "Agent hosts").
  int agents_per_process = 1;
};

void AddRunOptions(CLI::App* app, RunOptions& o);

/// Returns 0 when complete, 3 when stopped early (results kept and marked partial), 1 on a
/// setup error.
int RunDistributed(const Scenario& s, const std::string& out_dir, const RunOptions& o, std::string* used_dir = nullptr);

}  // namespace ftc
