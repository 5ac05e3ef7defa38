#include "ftc/run_command.h"

#include "ftc/cli_checks.h"
#include "ftc/cli_enum.h"
#include "ftc/logging.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <thread>

#include "ftc/cli_common.h"
#include "ftc/dds/bus.h"
#include "ftc/dds/node.h"
#include "ftc/dds/shm_files.h"
#include "ftc/dds/translate.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/inventory.h"
#include "ftc/launch_plan.h"
#include "ftc/process_group.h"
#include "ftc/records.h"
#include "ftc/run_collect.h"
#include "ftc/run_conflicts.h"
#include "ftc/run_monitor.h"
#include "ftc/run_output.h"
#include "ftc/run_report.h"
#include "ftc/scenario_yaml.h"
#include "ftc/security.h"
#include "ftc/status_gate.h"
#include "ftc_version.h"

namespace ftc {

void AddRunOptions(CLI::App* app, RunOptions& o) {
  AddEnumOption(*app, "--mode", o.mode, "how periods are paced: when their inputs are there, or by the clock");
  app->add_option("--rate", o.rate_hz, "realtime loop rate [Hz] (period h = 1/rate)")->check(CLI::Range(1.0, 100000.0));
  app->add_option("--stale-after", o.stale_after_s,
                  "realtime: a sample older than this [s] is missing and not used (default 0.05)")
      ->check(Positive("seconds"));
  app->add_option("--domain", o.domain, "DDS domain id (default: derived from the pid)")->check(CLI::Range(0, 232));
  AddEnumOption(*app, "--discovery", o.discovery,
                "auto (default): server from " + std::to_string(kServerDiscoveryFrom) +
                    " processes, else loopback; server: a Discovery Server ftc starts on 127.0.0.1 (docs/dds.md); "
                    "peers is an inventory's (--hosts)",
                {Discovery::kPeers});
  AddEnumOption(*app, "--transport", o.transport,
                "auto (default): shm for lock-step with every process on this machine, without --network, "
                "--secure or an XML profile, else udp; shm: shared memory between the processes (docs/dds.md)");
  app->add_option("--heartbeat-period", o.heartbeat_period_s,
                  "reliable writers' heartbeat [s]: how fast a lost sample is repaired (default 0.1 on "
                  "loopback, 0.02 on a network)")
      ->check(Positive("seconds"));
  app->add_option("--discovery-timeout", o.discovery_timeout_s, "seconds for every process to match its peers")
      ->check(Positive("seconds"));
  app->add_option("--stall-timeout", o.stall_timeout_s, "seconds without progress before a run counts as hung")
      ->check(Positive("seconds"));
  app->add_option("--bin-dir", o.bin_dir, "directory of ftc-leader, ftc-follower, ftc-plant");
  app->add_flag("!--no-progress", o.progress, "no progress line");
  app->add_flag(
      "--realtime-priority,!--no-realtime-priority", o.realtime_priority,
      "real time: agents ask for SCHED_FIFO and locked memory (default; refused where not permitted, and said so)");
  app->add_option("--network", o.network,
                  "lose and delay datagrams on send as this model says: loss=F,delay=D,jitter=J,seed=N (every process; "
                  "docs/dds.md)")
      ->check(bus::NetworkSpec());
  app->add_option("--secure", o.secure_dir,
                  "DDS Security directory from `ftc security init`: authenticated, access-controlled, encrypted")
      ->check(CLI::ExistingDirectory);
  app->add_option_function<std::string>(
         "--control-lead", [&o](const std::string& text) { o.control_lead_given = ParseControlLead(text); },
         "real time: compute each control this many periods ahead of the period it acts in, so that it "
         "reaches the plant in time over a network with a delay up to about (N + 0.35) periods; auto "
         "(default): the smallest N that covers --network's delay + jitter, 0 without --network")
      ->check(ControlLeadSpec());
  app->add_option("--mute-estimate", o.mute_estimate,
                  "fault injection (real time): I:FROM:TO makes follower I send no estimate over [FROM, TO) s, "
                  "cutting every link from I; the run reports when each link dropped and came back")
      ->check(bus::MuteSpec(true));
  AddEnumOption(*app, "--on-agent-loss", o.on_agent_loss,
                "a follower that dies, fails or goes silent: stop the run (default), or continue without it "
                "while every other follower still has a path to the leader (real time only)");
  AddEnumOption(*app, "--naming", o.naming,
                "ros2: ROS 2's DDS names (topics rt/ftc/..., types ftc_msgs::msg::dds_::T_, the domain from "
                "ROS_DOMAIN_ID, no partition), so that ros2 topic echo and rosbag2 see the run (docs/ros2.md)");
  AddEnumOption(*app, "--plant", o.plant,
                "builtin: ftc starts ftc-plant; external: everything but the plant, which another program provides "
                "(a robot driver, a HIL bridge; docs/plant-contract.md); ftc waits --discovery-timeout for it");
  app->add_option("--agents-per-process", o.agents_per_process,
                  "followers per process: 1 (default) gives each agent a process of its own; K > 1 packs K followers "
                  "into each ftc-agents process, on one participant, the leader and the plant alone "
                  "(docs/processes.md, \"Agent hosts\")")
      ->check(CLI::Range(1, kMaxFollowers));
  app->add_option("--hosts", o.hosts, "inventory file placing the agents on hosts (netns or ssh launchers)")
      ->check(CLI::ExistingFile);
}

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

/// The domain of the run: --domain, the inventory's, or the first free one from a pid-derived
/// start (two runs on one domain share its ports: the second discovers slowly or not at all).
/// A UDP port on 127.0.0.1 that nothing uses now (the kernel's choice), for a local Discovery
/// Server. Throws naming the reason when there is none.
int FreeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::runtime_error(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  const int error = errno;
  ::close(fd);
  if (!ok) throw std::runtime_error(std::string("cannot find a free UDP port on 127.0.0.1: ") + std::strerror(error));
  return ntohs(a.sin_port);
}

/// ftc participants (other runs) on `domain`, heard within about 1.2 s: the discovery
/// announcements come every 0.5 s (bus.cc), so a live participant is heard at least twice.
int FtcParticipantsOn(int domain, const RunOptions& o, const Inventory* inv, int max_participants) {
  bus::BusOptions bo = OrchestratorBusOptions(o, inv, domain, "ftc-domain-probe", max_participants - 8);
  bo.name = "domain-probe";
  bo.ftc_user_data = false;  // not counted by another run's probe
  bo.network = {};
  bo.security_dir.clear();  // no identity of its own; it only listens to the announcements
  try {
    bus::Bus probe(bo);
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1200);
    while (std::chrono::steady_clock::now() < until && probe.FtcPeers() == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const int count = probe.FtcPeers();
    probe.Shutdown();
    return count;
  } catch (const std::exception&) {
    return -1;  // cannot tell
  }
}

int ChooseDomain(const RunOptions& o, const Inventory* inv, int max_participants) {
  const bool given = o.domain >= 0 || (inv != nullptr && inv->domain >= 0);
  const bool ros2 = RunNaming(o, inv) == Naming::kRos2;
  if (!given && !ros2) return bus::FreeDomain(1 + static_cast<int>(::getpid() % 200), max_participants);
  const int domain = o.domain >= 0
                         ? o.domain
                         : (inv != nullptr && inv->domain >= 0 ? inv->domain : RosDomain(std::getenv("ROS_DOMAIN_ID")));
  // Ports in use say only that some participant is on the domain (a ROS 2 node, say). Warn
  // only for ftc's own (their user data, bus.h kFtcUserData), heard during a short listen.
  if (!bus::DomainPortsFree(domain, max_participants)) {
    if (const int others = FtcParticipantsOn(domain, o, inv, max_participants); others != 0)
      Logf(Level::kWarn,
           "ftc run: warning: DDS domain %d is in use on this host by %s: discovery may be slow or fail; leave out "
           "--domain to get a free one\n",
           domain, others > 0 ? (std::to_string(others) + " participants of another ftc run").c_str() : "another run");
  }
  return domain;
}

/// `key`: the run key the child reads from its stdin (--run-key -); none for infrastructure.
ChildProcess ToChild(const PlannedProcess& p, const bus::RunKey* key = nullptr) {
  ChildProcess c;
  c.name = p.name;
  c.argv = p.argv;
  c.log_path = p.log_path;
  if (key != nullptr) c.stdin_text = bus::RunKeyHex(*key) + "\n";
  return c;
}

/// An external plant reads the run key from RUN_DIR/run.key: mode 0600 in the mode-0700 run
/// directory, so no other user can read it (docs/plant-contract.md, "Run key").
void WriteRunKeyFile(const std::string& dir, const bus::RunKey& key) {
  const std::string path = dir + "/run.key";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0600);
  const std::string text = bus::RunKeyHex(key) + "\n";
  const bool ok = fd >= 0 && ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  const int err = errno;
  if (fd >= 0) ::close(fd);
  if (!ok) throw std::runtime_error("cannot write " + path + ": " + std::strerror(err));
}

/// ssh hosts: create the run directory there and copy the scenario.
void PrepareRemoteHosts(const Inventory& inv, const std::string& dir) {
  for (const auto& h : inv.hosts) {
    if (h.launcher != "ssh") continue;
    const std::string rd = h.run_dir.empty() ? dir : h.run_dir;
    Finished r = RunToCompletion(
        Remote("ssh", h, {h.ssh, "mkdir -p " + ShellQuote(rd + "/records") + " " + ShellQuote(rd + "/logs")}));
    if (r.rc == 0) r = RunToCompletion(Remote("scp", h, {dir + "/scenario.yaml", h.ssh + ":" + rd + "/scenario.yaml"}));
    if (r.rc != 0)
      throw std::runtime_error("cannot prepare " + rd + " on " + h.name + " (" + h.ssh + ") over ssh (exit " +
                               std::to_string(r.rc) + "): " + (r.output.empty() ? "no message" : r.output));
  }
}

void CollectRemoteRecords(const Inventory& inv, const std::string& dir) {
  for (const auto& h : inv.hosts) {
    if (h.launcher != "ssh") continue;
    const std::string rd = h.run_dir.empty() ? dir : h.run_dir;
    if (const Finished r = RunToCompletion(Remote("scp", h, {h.ssh + ":" + rd + "/records/*", dir + "/records/"}));
        r.rc != 0)
      Logf(Level::kError, "ftc run: could not collect the records of %s (%s): %s\n", h.name.c_str(), h.ssh.c_str(),
           r.output.c_str());
  }
}

/// Starts the discovery server (server discovery), and waits 0.5 s to see that it stays up.
void StartDiscoveryServer(const PlannedProcess& p, const std::string& dir, ProcessGroup& infra) {
  if (!p.config_path.empty()) {
    std::ofstream f(p.config_path);
    f << p.config_text;
    if (!f.flush()) throw std::runtime_error("cannot write " + p.config_path + ": " + std::strerror(errno));
  }
  infra.Start(ToChild(p));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  infra.Reap();
  if (!infra.children()[0].running)
    throw std::runtime_error("the discovery server on " + p.host->name + " " + infra.children()[0].ExitDescription() +
                             "; see " + dir + "/logs/discovery-server.log");
}

/// run.json: what tools that join a running run need, and the followers lost so far (`ftc
/// collect` reads them after a crash). Rewritten atomically on every loss.
void WriteRunJson(const std::string& dir, const LaunchPlan& plan, const RunOptions& o, ProcessGroup& group,
                  const std::vector<LostAgent>& lost = {}) {
  nlohmann::json run{{"domain", plan.domain},
                     {"partition", plan.partition},
                     {"discovery", EnumName(plan.discovery)},
                     {"transport", EnumName(o.transport)},
                     {"secure", !plan.orchestrator_bus.security_dir.empty()},
                     {"mode", EnumName(o.mode)},
                     {"orchestrator_pid", ::getpid()}};
  nlohmann::json pids = nlohmann::json::object();
  for (const auto& c : group.children()) {
    if (!c.external) pids[c.name] = c.pid;
  }
  run["pids"] = pids;
  nlohmann::json agents = nlohmann::json::object();  // agent -> the process that runs it
  for (std::size_t a = 0; a < plan.agents.size(); ++a)
    agents[plan.agents[a].name] = plan.processes[plan.process_of[a]].name;
  run["agents"] = agents;
  for (const auto& p : plan.agents) {
    // What a stand-in needs to take part: the coordinates of the run (docs/plant-contract.md).
    if (p.external) run["external"][p.name] = {{"argv", p.argv}};
  }
  run["lost"] = LostJson(lost, static_cast<int>(plan.agents.size()) - 2);
  WriteJsonAtomic(dir + "/run.json", run);
}

/// Ends the process of each follower lost since the last call, says so, and records it.
void HandleLosses(const RunMonitor& monitor, std::size_t* handled, ProcessGroup& group, const std::string& dir,
                  const LaunchPlan& plan, const RunOptions& o) {
  const auto& lost = monitor.lost();
  if (*handled == lost.size()) return;
  for (; *handled < lost.size(); ++*handled) {
    const LostAgent& l = lost[*handled];
    // SIGKILL, not SIGTERM: a frozen process must not run again, not even to send one more
    // sample of a period long past (its records are kept: they are written as it goes). An
    // ssh client gets SIGTERM, which ends the remote session.
    const std::size_t proc = plan.process_of[static_cast<std::size_t>(l.agent)];  // its own: K = 1 (RunDistributed)
    group.Signal(proc, plan.processes[proc].remote ? SIGTERM : SIGKILL);
    Logf(Level::kWarn, "ftc run: going on without %s (--on-agent-loss continue): %s\n",
         monitor.agents()[static_cast<std::size_t>(l.agent)].name.c_str(), l.reason.c_str());
  }
  try {
    WriteRunJson(dir, plan, o, group, lost);
  } catch (const std::exception& e) {
    Logf(Level::kError, "ftc run: %s\n", e.what());  // the summary still lists them
  }
}

/// Removes the /dev/shm files of dead processes (shm_files.h): those of children killed by a
/// signal, or of a run whose orchestrator was killed before this one. `until_clean`: a file too
/// young to judge (its owner may be creating it) is judged again once old enough.
void SweepShm(const char* when, bool until_clean) {
  constexpr double kMinAgeS = 2.0;  // far above the microseconds between creating and locking
  bus::ShmSweep sweep = bus::RemoveDeadShmFiles("/dev/shm", kMinAgeS);
  if (until_clean && sweep.young > 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(kMinAgeS + 0.1));
    const bus::ShmSweep again = bus::RemoveDeadShmFiles("/dev/shm", kMinAgeS);
    sweep.segments_removed += again.segments_removed;
    sweep.ports_removed += again.ports_removed;
    sweep.errors.insert(sweep.errors.end(), again.errors.begin(), again.errors.end());
  }
  if (const std::string what = bus::Describe(sweep); !what.empty())
    Logf(Level::kInfo, "ftc run: removed %s of dead processes from /dev/shm (%s)", what.c_str(), when);
  for (const auto& e : sweep.errors) Logf(Level::kWarn, "ftc run: cannot remove %s", e.c_str());
}

/// Adds an agent's writers (its READY) to the run's table; a malformed list, or a topic that
/// another agent already writes, ends the run.
bool AddWriters(const std::string& text, const std::string& who, bus::WriterTable* table, RunMonitor* monitor) {
  const auto writers = bus::ParseWriterTable(text);
  if (!writers) {
    monitor->Abort(who + " reported a malformed writer list");
    return false;
  }
  for (const auto& [topic, id] : *writers) {
    const auto [it, fresh] = table->emplace(topic, id);
    if (!fresh && it->second != id) {
      monitor->Abort("two processes write " + topic + " (the second: " + who + ")");
      return false;
    }
  }
  return true;
}

/// The supervisor's loop: feeds the monitor what the status topic and the process group show,
/// sends START when it says so, and returns when the run is over.
struct Supervised {
  double run_seconds = 0.0;
};
Supervised Supervise(RunMonitor& monitor, bus::Bus& bus, bus::Reader<ftc_msgs::AgentStatus>& status,
                     bus::Writer<ftc_msgs::RunControl>& control, ProcessGroup& group, const LaunchPlan& plan,
                     const Scenario& s, const RunOptions& o, const bus::RunKey& key, long long* seq,
                     const std::function<void()>& after_tick) {
  const int n = s.n();
  bus::WriterTable table;  // every agent's writers, from their READY: what START tells them
  Clock::time_point t_start{};
  auto last_print = Clock::now();
  long long progress_step = -2;
  const bool tty = o.progress && InfoEnabled() && ::isatty(STDERR_FILENO);
  for (;;) {
    bus.WaitUntil(Clock::now() + std::chrono::milliseconds(50), [&] { return !status.empty(); });
    {
      auto lock = bus.Lock();
      // Every queued status passed the gate on arrival (SetAdmission): signed, fresh, the agent's.
      for (; !status.empty(); status.PopFront()) {
        const auto& m = status.front().sample;
        const int agent = static_cast<int>(m.agent());
        const auto state = static_cast<bus::AgentState>(m.state());
        if (state == bus::AgentState::kReady && !AddWriters(m.writers(), AgentName(agent, n), &table, &monitor))
          continue;
        monitor.OnStatus({agent, state, m.step(), m.pid(), m.message(), m.clock_offset_s(), m.foreign(),
                          m.foreign_from(), m.version()},
                         Clock::now());
      }
    }
    for (std::size_t idx : group.Reap()) {
      const ChildProcess& c = group.children()[idx];
      if (c.signal != 0) SweepShm("after a child was killed", false);
      // A host's exit is each of its agents' (those done by then stay done).
      const bool host = c.name != AgentName(plan.hosted[idx].front(), n);  // an ftc-agents process
      std::string how = c.ExitDescription();
      if (const std::string said = c.exit_code != 0 ? LastLoggedError(c.log_path) : ""; !said.empty())
        how += " (its log: \"" + said + "\")";
      for (int agent : plan.hosted[idx]) monitor.OnExit(agent, c.pid, how, host ? c.name : "");
    }
    if (g_stop_requested.load()) monitor.OnInterrupt();
    const bool matched = control.Matched() >= n + 2 && status.Matched() >= n + 2;
    const RunMonitor::Action a = monitor.Tick(Clock::now(), matched);
    after_tick();
    if (a == RunMonitor::Action::kEnd) break;
    if (a == RunMonitor::Action::kStart) {
      ftc_msgs::RunControl m;
      m.command(static_cast<unsigned>(bus::Command::kStart));
      m.t0_ns(bus::WallClockNs() + 200'000'000);  // real time starts 0.2 s from now
      m.seq(++*seq);
      m.writers(bus::FormatWriterTable(table));
      bus::Sign(key, m);
      control.Write(m);
      Logf(Level::kDebug, "START: writers %s", m.writers().c_str());
      t_start = Clock::now();
      Logf(Level::kInfo, "ftc run: every process matched its peers after %.2f s; started\n",
           monitor.discovery_seconds());
      continue;
    }
    const long long min_step = monitor.min_step();
    if (monitor.phase() == RunMonitor::Phase::kRunning && o.progress && InfoEnabled() &&
        Clock::now() - last_print > std::chrono::milliseconds(500) && min_step != progress_step) {
      const double wall = Seconds(Clock::now() - t_start);
      std::fprintf(stderr, "%s[%s] t = %.3f / %.3f s   %.0f periods/s%s", tty ? "\r" : "", EnumName(o.mode).c_str(),
                   static_cast<double>(std::max(0LL, min_step)) * s.Period(), s.simulation.duration,
                   wall > 0 ? static_cast<double>(std::max(0LL, min_step)) / wall : 0.0, tty ? "   " : "\n");
      last_print = Clock::now();
      progress_step = min_step;
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  return {t_start == Clock::time_point{} ? 0.0 : Seconds(Clock::now() - t_start)};
}

std::vector<ProcessFacts> FactsOf(const RunMonitor& monitor, ProcessGroup& group, const LaunchPlan& plan,
                                  const Inventory* inv) {
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  std::vector<ProcessFacts> out;
  for (std::size_t a = 0; a < monitor.agents().size(); ++a) {
    const ChildProcess& c = group.children()[plan.process_of[a]];
    const AgentView& v = monitor.agents()[a];
    const std::string& name = plan.agents[a].name;
    std::string where = host;
    if (inv != nullptr) {
      const HostSpec& h = inv->HostOf(name);
      where = h.name + " (" + h.address + ", " + h.launcher + ")";
    }
    if (c.name != name) where += ", in " + c.name;  // an agent host (ftc-agents)
    out.push_back({name, c.pid, where, c.ExitDescription(), bus::StateName(v.state), v.step, v.message,
                   v.clock_offset_s, v.foreign, v.foreign_from});
  }
  return out;
}

/// Theorem 3's gain conditions on what remains of the graph: each axis's (its own design, in
/// R^d), named with its axis there.
std::vector<Condition> RemainingConditions(const Scenario& s, const GraphModel& g, const RemainingGraph& rest) {
  std::vector<Condition> out;
  const int m = static_cast<int>(rest.followers.size());
  for (int a = 0; a < s.dimension(); ++a) {
    const Scenario axis = s.dimension() > 1 ? AxisScenario(s, a) : s;
    for (Condition c : ObserverGainConditions(axis, ComputeDesign(axis, g), m, rest.lambda_min)) {
      if (s.dimension() > 1) c.name += " (axis " + std::to_string(a + 1) + ")";
      out.push_back(std::move(c));
    }
  }
  return out;
}

/// A run's options resolved and checked against each other, the scenario and the inventory.
struct CheckedRun {
  RunOptions o;  ///< resolved (ResolveRun)
  Scenario s;    ///< the period from --rate in real time
  GraphModel g;
  Design d;
  Inventory inventory;  ///< --hosts, or the local Discovery Server's
  bool has_inventory = false;
  [[nodiscard]] const Inventory* inv() const { return has_inventory ? &inventory : nullptr; }
};

/// 0. Resolve and check: every auto decided, every conflict of the options with each other,
/// the scenario, the inventory and the --secure directory, and every error of the inventory,
/// in one pass (thrown as ScenarioError: exit 2). Nothing is created before it.
CheckedRun CheckRun(const Scenario& input, const RunOptions& given) {
  CheckedRun r;
  r.o = ResolveRun(given, input.n(), std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"));
  const RunOptions& o = r.o;
  if (!given.control_lead_given && o.control_lead > 0)
    Logf(Level::kInfo,
         "ftc run: --control-lead auto: %d periods, so that controls reach the plant within the network model's "
         "delay + jitter at %g Hz (docs/dds.md, \"Control lead\")",
         o.control_lead, o.rate_hz);
  if (given.discovery == Discovery::kAuto && o.discovery == Discovery::kServer)
    Logf(Level::kInfo,
         "ftc run: %d followers: discovery through a Discovery Server on 127.0.0.1 (--discovery auto; "
         "--discovery loopback keeps simple discovery; docs/dds.md)",
         input.n());
  r.s = input;
  if (o.mode == Mode::kRealtime) r.s.simulation.period = 1.0 / o.rate_hz;  // h from the rate; dt stays the plant's
  if (auto errors = ValidateScenario(r.s); !errors.empty()) throw ScenarioError(errors);
  r.g = BuildGraphModel(r.s.graph);
  r.d = ComputeDesign(r.s, r.g);
  std::vector<std::string> inventory_errors;
  if (!o.hosts.empty()) {
    try {
      r.inventory = LoadInventory(o.hosts, r.s.n());
      r.has_inventory = true;
    } catch (const ScenarioError& e) {
      inventory_errors = e.errors();
    }
  } else if (o.discovery == Discovery::kServer) {
    r.inventory = LocalServerInventory(FreeUdpPort());
    r.has_inventory = true;
  }
  std::vector<std::string> conflicts = RunConflicts(given, o, r.s, r.inv());
  // Every file of every identity, and permissions that grant the topics of this scenario's graph
  // (every phase): else an agent fails as it makes its participant or its first reader, with
  // Fast DDS's words only.
  if (const std::string sd = SecureDir(o, r.inv()); !sd.empty()) {
    for (std::string& gap : SecureDirProblems(sd, r.s, RunNaming(o, r.inv()))) conflicts.push_back(std::move(gap));
  }
  if (!inventory_errors.empty()) {
    if (conflicts.empty()) throw ScenarioError(inventory_errors, "invalid inventory");
    for (const auto& e : inventory_errors) conflicts.push_back("the inventory: " + e);
  }
  if (!conflicts.empty()) throw ScenarioError(std::move(conflicts), "conflicting options");
  return r;
}

/// The run directory, the user's alone (mode 700, files 600: run.json names the domain and
/// partition, the logs the processes' command lines; the agents inherit the mask), with
/// records/, logs/, the placeholder summary and the run's scenario.yaml.
std::string PrepareRunDir(const std::string& out_dir_flag, const CheckedRun& r) {
  ::umask(077);
  std::string dir = PrepareOutputDir(out_dir_flag, EnumName(r.o.mode), r.s);
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all, std::filesystem::perm_options::replace);
  std::filesystem::create_directories(dir + "/records");
  std::filesystem::create_directories(dir + "/logs");
  WritePlaceholderSummary(dir + "/summary.json", EnumName(r.o.mode));
  std::ofstream sc(dir + "/scenario.yaml");
  sc << ScenarioToYaml(r.s);
  if (!sc) throw std::runtime_error("cannot write " + dir + "/scenario.yaml");
  return dir;
}

/// What the supervised, stopped and collected run leaves for its report.
struct FinishedRun {
  const LaunchPlan& plan;
  const RunMonitor& monitor;
  ProcessGroup& group;
  const StatusGate& gate;
  const Supervised& sup;
  const CollectedRun& collected;
  std::string secure;  ///< the DDS Security directory; empty: not secure
};

/// 4. Report: the run's status and facts into summary.json (a short one in place of the
/// placeholder when the disk is full) and onto the terminal. Returns the exit code.
int ReportRun(const CheckedRun& r, const std::string& dir, const FinishedRun& f) {
  const RunOptions& o = r.o;
  const Scenario& s = r.s;
  const int n = s.n();
  const RunMonitor& monitor = f.monitor;
  const MergeResult& merged = f.collected.merged;
  const std::string& write_error = f.collected.write_error;
  std::vector<int> lost;
  for (const LostAgent& l : monitor.lost()) lost.push_back(l.agent);
  RunStatus st;
  st.mode = EnumName(o.mode);
  st.completed = monitor.failure().empty() && merged.problem.empty() && write_error.empty();
  for (const std::string& why : {monitor.failure(), merged.problem, write_error}) {
    if (!why.empty()) st.reason += (st.reason.empty() ? "" : "; ") + why;
  }
  const std::string keep = "; every process's records are kept in " + dir + "/records: `ftc collect " + dir +
                           "` rebuilds trajectory.csv and summary.json from them";
  if (!write_error.empty()) st.reason += keep;
  st.periods = merged.periods;
  st.wall_seconds = f.sup.run_seconds;
  DistributedFacts facts;
  facts.mode = o.mode;
  facts.domain = f.plan.domain;
  facts.partition = f.plan.partition;
  facts.discovery = f.plan.discovery;
  facts.transport = o.transport;
  facts.hosts = o.hosts;
  facts.security = f.secure;
  facts.discovery_seconds = monitor.discovery_seconds();
  facts.run_seconds = f.sup.run_seconds;
  facts.periods = merged.periods;
  facts.rate_hz = o.rate_hz;
  facts.control_lead = o.control_lead;
  facts.realtime_priority = o.realtime_priority;
  facts.followers = n;
  facts.processes = FactsOf(monitor, f.group, f.plan, r.inv());
  facts.lost = monitor.lost();
  if (!lost.empty()) {
    long long first = s.Steps();  // the remaining graph from the phase of the first loss on
    for (const LostAgent& l : monitor.lost()) first = std::min(first, std::max(0LL, l.step));
    facts.remaining = Remaining(BuildScheduleModels(s.graph), lost, PhaseAt(s.graph, first, s.Period()));
    facts.remaining_conditions = RemainingConditions(s, r.g, *facts.remaining);
  }
  facts.foreign_status = f.gate.rejected();
  facts.foreign_status_from = f.gate.first_rejected();
  if (o.mode == Mode::kRealtime) {
    std::vector<std::string> names;
    for (const auto& p : facts.processes) names.push_back(p.name);
    facts.loops = ReadLoopStats(dir, names);
  }
  // A frozen or dead process overruns too: the run is named for that (monitor.failure()), and
  // overload only when every process kept reporting.
  if (const Overrun worst = WorstOverrun(facts); worst.Overloaded() && monitor.failure().empty()) {
    // Not the protocol's figures: the machine did not keep up (issue: such a run looked complete).
    st.completed = false;
    char why[256];
    std::snprintf(why, sizeof why,
                  "overloaded: %s overran %.1f %% of its periods (more than %.0f %%, %lld periods): this machine did "
                  "not keep up "
                  "with %d followers at %g Hz",
                  worst.process.c_str(), 100.0 * worst.ratio, 100.0 * kOverloadedRatio, worst.overruns, n, o.rate_hz);
    st.reason += (st.reason.empty() ? "" : "; ") + std::string(why);
  }
  const nlohmann::json summary = AddDistributedFacts(f.collected.summary(st), facts);
  try {
    WriteJsonAtomic(dir + "/summary.json", summary);
  } catch (const std::exception& e) {
    // The disk is full: the placeholder's blocks still hold a short summary that says so.
    const nlohmann::json short_summary = {
        {"mode", EnumName(o.mode)},
        {"partial", true},
        {"partial_reason", PrintableText(std::string(e.what()) + "; " + st.reason, 3000) + keep},
        {"periods_recorded", st.periods}};
    if (const std::string why = OverwriteSummaryInPlace(dir + "/summary.json", short_summary); !why.empty())
      Logf(Level::kError, "ftc run: %s\n", why.c_str());
    throw std::runtime_error(e.what() + keep);
  }
  if (!o.quiet) std::printf("%s", FormatRunReport(summary, facts, dir).c_str());
  if (!st.completed) {
    Logf(Level::kError, "ftc run: stopped early: %s\n", st.reason.c_str());
    return kExitPartial;
  }
  return kExitOk;
}

}  // namespace

int RunDistributed(const Scenario& input, const std::string& out_dir_flag, const RunOptions& given,
                   std::string* used_dir) {
  const CheckedRun checked = CheckRun(input, given);
  const RunOptions& o = checked.o;
  const Scenario& s = checked.s;
  const Inventory* inv = checked.inv();
  const int n = s.n();
  const std::string dir = PrepareRunDir(out_dir_flag, checked);
  if (used_dir != nullptr) *used_dir = dir;
  const std::string secure = SecureDir(o, inv);  // empty: not a secure run
  if (!secure.empty() && inv != nullptr && inv->discovery == Discovery::kMulticast)
    Logf(Level::kWarn,
         "ftc run: warning: secure runs with multicast discovery often leave a pair of processes "
         "unauthenticated with Fast DDS 2.9 (3 of 4 runs in our tests); discovery 'peers' does not "
         "(docs/security.md)\n");
  // 1. Plan.
  const int domain = ChooseDomain(o, inv, n + 8);
  const std::string partition =
      "ftc-" + std::to_string(::getpid()) + "-" + std::to_string(bus::WallClockNs() % 1000000007);
  ProcessGroup infra;  // the discovery server: started first, stopped after the agents
  if (const auto ds = PlanDiscoveryServer(inv, dir)) StartDiscoveryServer(*ds, dir, infra);
  // The run key (run_key.h): drawn here, handed to each process on its stdin. The gate checks
  // every status on arrival, so forged ones never take a slot of the reader's queue.
  const bus::RunKey key = bus::NewRunKey();
  StatusGate gate(key, std::vector<long long>(static_cast<std::size_t>(n) + 2, 0));
  // Declared before the bus, so it outlives every delivery that may call it.
  bus::Bus busy(OrchestratorBusOptions(o, inv, domain, partition, n));
  auto status = busy.MakeReader<ftc_msgs::AgentStatus>(bus::kStatusTopic, bus::Qos::kStatus, n + 3);
  {
    auto lock = busy.Lock();
    status->SetAdmission([&gate](const ftc_msgs::AgentStatus& m, const bus::WriterId& w) { return gate.Admit(m, w); });
  }
  auto control = busy.MakeWriter<ftc_msgs::RunControl>(bus::kRunControlTopic, bus::Qos::kCommand);
  // The agents obey START/STOP from this writer only (a forged STOP from elsewhere is foreign).
  const LaunchPlan plan = PlanLaunch(s, o, inv, dir, o.bin_dir.empty() ? ExecutableDir() : o.bin_dir, domain, partition,
                                     bus::ToHex(control->Id()));
  for (const auto& p : plan.processes) {
    if (!p.remote && !p.external && ::access(p.executable.c_str(), X_OK) != 0)
      throw std::runtime_error("cannot find the agent executable " + p.executable + " (--bin-dir)");
  }
  // 2. Start and supervise.
  if (o.plant == PlantSource::kExternal) WriteRunKeyFile(dir, key);
  SweepShm("left by an earlier run that was killed", false);
  if (inv != nullptr) PrepareRemoteHosts(*inv, dir);
  ProcessGroup group;
  const auto t_launch = Clock::now();
  for (const auto& p : plan.processes) {
    if (p.external) {
      group.AddExternal(ToChild(p));
      Logf(Level::kInfo,
           "ftc run: waiting up to %g s for an external plant on domain %d, partition %s (docs/plant-contract.md); "
           "ftc-plant stands in for one as: %s",
           o.discovery_timeout_s, domain, partition.c_str(), ShellLine(p.argv).c_str());
      continue;
    }
    Logf(Level::kDebug, "starting %s: %s", p.name.c_str(), ShellLine(p.argv).c_str());
    group.Start(ToChild(p, &key));
  }
  WriteRunJson(dir, plan, o, group);
  if (plan.processes.size() == plan.agents.size()) {
    Logf(Level::kInfo,
         "ftc run: %d processes (leader, %d followers, plant) on domain %d, partition %s; logs in %s/logs\n", n + 2, n,
         domain, partition.c_str(), dir.c_str());
  } else {
    Logf(Level::kInfo,
         "ftc run: %zu processes (leader, %d followers in %zu agent hosts of up to %d, plant) on domain %d, partition "
         "%s; logs in %s/logs\n",
         plan.processes.size(), n, plan.processes.size() - 2, o.agents_per_process, domain, partition.c_str(),
         dir.c_str());
  }
  RunMonitor monitor(n, s.Steps(), o.discovery_timeout_s, o.stall_timeout_s, t_launch);
  // A process the kernel shows stopped is named frozen after the liveness window, not the
  // stall timeout (real time: 50 periods, 0.5 s at least; lock-step, which reports every
  // second while it waits: 1.5 s).
  monitor.SetLivenessWindow(
      o.mode == Mode::kRealtime ? LivenessWindow(o.rate_hz, o.stall_timeout_s) : std::min(1.5, o.stall_timeout_s),
      [&group, &plan](int agent) {
        const std::size_t proc = plan.process_of[static_cast<std::size_t>(agent)];
        const ChildProcess& c = group.children()[proc];
        return plan.processes[proc].remote || c.external || !c.running ? '?' : ProcessState(c.pid);
      });
  if (o.on_agent_loss == AgentLossPolicy::kContinue)
    monitor.ContinueWithout(BuildScheduleModels(s.graph),
                            [&s](long long k) { return PhaseAt(s.graph, k, s.Period()); });
  std::vector<std::string> hosts;
  for (const auto& p : plan.agents) hosts.push_back(p.host != nullptr ? p.host->name : "this machine");
  monitor.ExpectVersion(FTC_BUILD_VERSION, hosts);
  std::vector<long long> launched;  // agent a's process's pid
  for (std::size_t a = 0; a < plan.agents.size(); ++a) {
    const std::size_t proc = plan.process_of[a];
    launched.push_back(plan.processes[proc].remote || plan.processes[proc].external
                           ? 0
                           : static_cast<long long>(group.children()[proc].pid));
  }
  std::vector<bus::IdentityPrefix> identities;  // secure: who each agent authenticated as
  if (!secure.empty()) {
    for (const auto& p : plan.agents)
      identities.push_back(bus::IdentityGuidPrefix(bus::SecurityFiles(secure, p.name).certificate));
  }
  {
    auto lock = busy.Lock();
    gate.SetLaunched(launched, identities);
  }
  long long seq = 0;
  std::size_t losses_handled = 0;
  const Supervised sup = Supervise(monitor, busy, *status, *control, group, plan, s, o, key, &seq,
                                   [&] { HandleLosses(monitor, &losses_handled, group, dir, plan, o); });
  // Stop everyone: the STOP command first (they finish their lingering), then signals.
  ftc_msgs::RunControl stop;
  stop.command(static_cast<unsigned>(bus::Command::kStop));
  stop.seq(++seq);
  bus::Sign(key, stop);
  control->Write(stop);
  // After a failure the others are waiting and end within milliseconds of STOP; the one that
  // failed may be hung or frozen, and gets its signals after 1 s.
  if (!monitor.failure().empty()) Logf(Level::kWarn, "ftc run: stopping: %s\n", monitor.failure().c_str());
  if (!group.WaitAll(monitor.failure().empty() ? 10.0 : 1.0)) group.TerminateAll(3.0);
  group.Reap();
  infra.TerminateAll(3.0, SIGINT);  // fast-discovery-server removes its /dev/shm segments on SIGINT only
  busy.Shutdown();                  // before `status` and `control` go out of scope
  const bool killed = std::any_of(group.children().begin(), group.children().end(),
                                  [](const ChildProcess& c) { return c.signal != 0; });
  SweepShm("after the run", killed);
  // 3. Collect.
  if (inv != nullptr) CollectRemoteRecords(*inv, dir);
  std::vector<int> lost;
  for (const LostAgent& l : monitor.lost()) lost.push_back(l.agent);
  const CollectedRun collected = CollectRun(s, dir, o.mode, dir + "/trajectory.csv", lost);
  if (!collected.write_error.empty()) Logf(Level::kError, "ftc run: %s\n", collected.write_error.c_str());
  return ReportRun(checked, dir, {plan, monitor, group, gate, sup, collected, secure});
}

}  // namespace ftc
