#pragma once
// `ftc run`, part 1 of 4 (plan, supervise, collect, report): the launch plan. A pure function
// from the scenario, the options and the inventory to the processes to start, with their
// exact command lines, and the orchestrator's own bus settings. Nothing is started or probed
// here (the caller picks the domain and checks the executables), so it is tested alone.

#include <optional>
#include <string>
#include <vector>

#include "ftc/dds/bus.h"
#include "ftc/inventory.h"
#include "ftc/run_command.h"
#include "ftc/scenario.h"

namespace ftc {

/// One process to start: name ("leader", "follower-3", "plant", "discovery-server"), its
/// command line as run on this machine (wrapped for netns or ssh), and its log.
struct PlannedProcess {
  std::string name;
  std::vector<std::string> argv;
  std::string log_path;
  std::string executable;          ///< the agent executable (checked locally unless `remote`)
  bool remote = false;             ///< started over ssh: the executable is on another machine
  bool external = false;           ///< not started by ftc (--plant external): argv is how ftc-plant would stand in
  const HostSpec* host = nullptr;  ///< where it runs (nullptr: this machine, no inventory)
  /// A file to write before the start: path (on this machine) and content. The discovery
  /// server's Fast DDS profile (DiscoveryServerProfile).
  std::string config_path, config_text;
};

struct LaunchPlan {
  int domain = 0;
  std::string partition;
  Discovery discovery = Discovery::kLoopback;
  int max_participants = 0;
  std::string server_address;                      ///< discovery server ADDR:PORT ("server" discovery)
  std::optional<PlannedProcess> discovery_server;  ///< started first, stopped last
  std::vector<PlannedProcess> agents;              ///< index a: 0 leader, 1..N followers, N+1 plant
  /// What is started: `agents` itself with one agent per process (the default), or, with
  /// --agents-per-process K > 1, the leader, agent hosts of up to K followers each (ftc-agents
  /// --agents, the followers of one machine together, in order) and the plant.
  std::vector<PlannedProcess> processes;
  std::vector<std::vector<int>> hosted;  ///< processes[p] runs agents hosted[p]
  std::vector<std::size_t> process_of;   ///< agent a runs in processes[process_of[a]]
  bus::BusOptions orchestrator_bus;
};

/// `ftc run --discovery server` without an inventory: every agent on this machine at 127.0.0.1,
/// with a Fast DDS Discovery Server that ftc starts on 127.0.0.1:`port` and stops after the run
/// (docs/dds.md, "Discovery at scale"). Its traffic stays on loopback like the default's.
Inventory LocalServerInventory(int port);

/// From this many participants (processes) on, `--discovery auto` (ftc run's default) takes a
/// local Discovery Server: 50 followers, one per process, and the leader and the plant. Simple
/// discovery grows with the square of the participants, the server with their number. Measured
/// on 2 cores (bench/discovery_bench.py, docs/dds.md, "Discovery at scale"): 52 processes
/// discovered in 2.5 s through it against 6.7 s simple, 22 alike (1.4 s against 1.8 s), and
/// with agent hosts (4 processes) simple discovery is the quicker up to N = 100 (0.85 s against
/// 2.1 s) and close at N = 200 (2.7 s against 2.2 s).
constexpr int kServerDiscoveryFrom = 52;
/// The participants of a local run of n followers, `k` to a process: the leader, the plant and
/// ceil(n / k) follower processes.
int LocalParticipants(int n, int k);
/// `o` with `--discovery auto` decided for n followers: kServer from kServerDiscoveryFrom
/// participants on (LocalParticipants with o.agents_per_process) when the run is on this
/// machine alone (no --hosts), not secure (a Discovery Server has no identity) and uses ftc's
/// naming; kLoopback otherwise. Other values unchanged.
RunOptions ResolveDiscovery(const RunOptions& o, int n);
/// `o` with `--transport auto` decided: kShm (shared memory between the processes, UDP on
/// 127.0.0.1 for discovery) for a lock-step run whose processes all run on this machine (no
/// --hosts), with no --network model (it models UDP), not secure, and with no Fast DDS XML
/// profile (`profiles_file`, FASTRTPS_DEFAULT_PROFILES_FILE) choosing the transports; kUdp
/// otherwise. Real time keeps UDP: with locked memory (--realtime-priority) each first sample
/// from a peer maps and faults in that peer's segment, and the first 6 to 13 periods went
/// without inputs. Measured in docs/dds.md, "Shared memory". Other values unchanged.
RunOptions ResolveTransport(const RunOptions& o, const char* profiles_file);

/// Every request of `given` decided, once, for a run of n followers: ResolveDiscovery, then
/// ResolveTransport (with `profiles_file`), then ResolveControlLead. What PlanLaunch takes.
RunOptions ResolveRun(const RunOptions& given, int n, const char* profiles_file);

/// --control-lead resolved into control_lead: the number given, or for auto the smallest lead
/// that covers the link model's delay + jitter in real time (realtime::AutoControlLead), 0 in
/// lock-step (which has no delay to lead) and without --network.
RunOptions ResolveControlLead(const RunOptions& o);

/// ROS 2's domain from the value of ROS_DOMAIN_ID (nullptr or empty: 0, ROS 2's default).
/// Throws std::invalid_argument naming the variable when it is no integer in 0..232.
int RosDomain(const char* ros_domain_id);
/// The run's DDS naming: --naming, else the inventory's dds.naming, else kFtc.
Naming RunNaming(const RunOptions& o, const Inventory* inv);
/// "leader" (0), "follower-i" (1..n), "plant" (n+1).
std::string AgentName(int agent, int n);
/// A double as a command-line argument, every digit kept (std::to_string rounds 1e-7 to 0).
std::string Exact(double v);
/// One word for a POSIX shell: single-quoted, with embedded single quotes escaped.
std::string ShellQuote(const std::string& word);
/// Words joined as one shell line, each quoted.
std::string ShellLine(const std::vector<std::string>& argv);
/// The command that runs argv on a host: as is (local or no host), in a network namespace,
/// or over ssh (BatchMode, ConnectTimeout 10 s, the host's options).
std::vector<std::string> OnHost(const HostSpec* h, const std::vector<std::string>& argv);
/// ssh or scp ("tool") with the host's options, then `rest`.
std::vector<std::string> Remote(const char* tool, const HostSpec& h, const std::vector<std::string>& rest);

/// The DDS Security directory of the run on this machine: --secure, else the inventory's
/// `security`, else "" (no security).
std::string SecureDir(const RunOptions& o, const Inventory* inv);

/// The orchestrator's own bus: the run's domain, partition and discovery (n followers).
bus::BusOptions OrchestratorBusOptions(const RunOptions& o, const Inventory* inv, int domain,
                                       const std::string& partition, int n);
/// The Fast DDS XML profile of a discovery server listening on `address`: UDP on `address`
/// and 127.0.0.1 only, with each socket's receive buffer at bus::kUdpReceiveBufferBytes. A
/// server takes every client's discovery traffic on one port, and with the kernel's default
/// buffer it dropped hundreds of datagrams while 100 clients discovered (docs/dds.md, "Port
/// mapping and buffers").
std::string DiscoveryServerProfile(const std::string& address);
/// The discovery server to start ("server" discovery with a server host), if any. A server on
/// this machine or in a network namespace of it reads DiscoveryServerProfile from the run
/// directory (`-x`); one over ssh keeps Fast DDS's defaults.
std::optional<PlannedProcess> PlanDiscoveryServer(const Inventory* inv, const std::string& dir);

/// The followers 1..n in groups that share a process: consecutive followers of one host
/// together (host_of[i - 1] names follower i's host; empty: all on one machine), at most
/// k_of[i - 1] in the group follower i opens (its host's agents_per_process).
std::vector<std::vector<int>> PackFollowers(int n, const std::vector<int>& k_of,
                                            const std::vector<std::string>& host_of = {});
/// The same with k for every follower.
std::vector<std::vector<int>> PackFollowers(int n, int k, const std::vector<std::string>& host_of = {});

/// The plan of a run in `dir` on `domain` and `partition`, from resolved options (ResolveRun;
/// throws std::logic_error on an undecided kAuto). `inv` is the inventory (nullptr: every
/// process on this machine, o.discovery); `bin` the directory of the agent executables;
/// `control_writer` the GUID of the orchestrator's run-control writer, the only one whose
/// START/STOP the agents obey (empty: any).
LaunchPlan PlanLaunch(const Scenario& s, const RunOptions& o, const Inventory* inv, const std::string& dir,
                      const std::string& bin, int domain, const std::string& partition,
                      const std::string& control_writer = "");

}  // namespace ftc
