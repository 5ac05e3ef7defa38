#include "ftc/run_command.h"
#include "ftc/cli_checks.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "ftc/cli_common.h"
#include "ftc/dds/bus.h"
#include "ftc/dds/node.h"
#include "ftc/dds/translate.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/inventory.h"
#include "ftc/process_group.h"
#include "ftc/records.h"
#include "ftc/run_output.h"
#include "ftc/scenario_yaml.h"

namespace ftc {

void AddRunOptions(CLI::App* app, RunOptions& o) {
  app->add_option("--mode", o.mode, "lockstep | realtime")->check(CLI::IsMember({"lockstep", "realtime"}));
  app->add_option("--rate", o.rate_hz, "realtime loop rate [Hz] (period h = 1/rate)")->check(CLI::Range(1.0, 100000.0));
  app->add_option("--stale-after", o.stale_after_s,
                  "realtime: a sample older than this [s] is missing and not used (default 0.05)")
      ->check(Positive("seconds"));
  app->add_option("--domain", o.domain, "DDS domain id (default: derived from the pid)")->check(CLI::Range(0, 232));
  app->add_option("--discovery", o.discovery, "loopback (default) | multicast")
      ->check(CLI::IsMember({"loopback", "multicast"}));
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
  app->add_option("--hosts", o.hosts, "inventory file placing the agents on hosts (netns or ssh launchers)")
      ->check(CLI::ExistingFile);
}

namespace {

/// A double as a command-line argument, every digit kept (std::to_string rounds 1e-7 to 0).
std::string Exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

using Clock = std::chrono::steady_clock;

struct AgentView {
  std::string name;
  bus::AgentState state = bus::AgentState::kStarting;
  long long step = -1;
  long long pid = 0;
  std::string message;
  double clock_offset_s = 0.0;
  bool seen = false;
  Clock::time_point last_seen{};
  std::size_t child = 0;  ///< index in the process group
};

std::string AgentName(int agent, int n) {
  if (agent == 0) return "leader";
  if (agent == n + 1) return "plant";
  return "follower-" + std::to_string(agent);
}

double Seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

/// The command that runs argv on a host: as is (local), in a network namespace, or over ssh.
std::vector<std::string> OnHost(const HostSpec* h, const std::vector<std::string>& argv) {
  if (h == nullptr || h->launcher == "local") return argv;
  std::vector<std::string> cmd;
  if (h->launcher == "netns") {
    cmd = {"ip", "netns", "exec", h->netns};
    cmd.insert(cmd.end(), argv.begin(), argv.end());
    return cmd;
  }
  std::string line;  // ssh: one shell line on the remote side, each word single-quoted
  for (const auto& a : argv) {
    std::string q = "'";
    for (char ch : a) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    line += (line.empty() ? "" : " ") + q + "'";
  }
  std::vector<std::string> ssh = {"ssh", "-o", "BatchMode=yes", "-o", "ConnectTimeout=10"};
  ssh.insert(ssh.end(), h->ssh_options.begin(), h->ssh_options.end());
  ssh.push_back(h->ssh);
  ssh.push_back("exec " + line);
  return ssh;
}

/// ssh or scp with the host's options, then `rest`.
std::vector<std::string> Remote(const char* tool, const HostSpec& h, const std::vector<std::string>& rest) {
  std::vector<std::string> cmd = {tool, "-q", "-o", "BatchMode=yes"};
  cmd.insert(cmd.end(), h.ssh_options.begin(), h.ssh_options.end());
  cmd.insert(cmd.end(), rest.begin(), rest.end());
  return cmd;
}

/// Runs a short command to completion (ssh/scp set-up and collection); returns its exit code.
int RunQuiet(const std::vector<std::string>& argv) {
  std::string cmd;
  for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + ("'" + a + "'");
  return std::system(cmd.c_str());
}

}  // namespace

int RunDistributed(const Scenario& input, const std::string& out_dir_flag, const RunOptions& o, std::string* used_dir) {
  Scenario s = input;
  if (o.mode == "realtime") s.simulation.period = 1.0 / o.rate_hz;  // h from the rate; dt stays the plant's step
  if (auto errors = ValidateScenario(s); !errors.empty()) throw ScenarioError(errors);
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const int n = s.n();
  const std::string dir = PrepareOutputDir(out_dir_flag, o.mode, s);
  if (used_dir != nullptr) *used_dir = dir;
  std::filesystem::create_directories(dir + "/records");
  std::filesystem::create_directories(dir + "/logs");
  WriteJsonAtomic(dir + "/summary.json", PartialPlaceholder(o.mode));
  {
    std::ofstream sc(dir + "/scenario.yaml");
    sc << ScenarioToYaml(s);
    if (!sc) throw std::runtime_error("cannot write " + dir + "/scenario.yaml");
  }
  Inventory inv;
  const bool multi = !o.hosts.empty();
  if (multi) inv = LoadInventory(o.hosts, n);
  const std::string discovery = multi ? inv.discovery : o.discovery;
  const int max_participants = n + 8;
  int domain =
      o.domain >= 0 ? o.domain : (multi && inv.domain >= 0 ? inv.domain : 1 + static_cast<int>(::getpid() % 200));
  if (o.domain < 0 && !(multi && inv.domain >= 0)) {
    // Two runs on one domain share its ports: the second discovers slowly or not at all.
    domain = bus::FreeDomain(domain, max_participants);
  } else if (!bus::DomainPortsFree(domain, max_participants)) {
    std::fprintf(stderr,
                 "ftc run: warning: DDS domain %d is in use on this host (another run?): discovery may be slow or "
                 "fail; leave out --domain to get a free one\n",
                 domain);
  }
  std::string server_address;
  if (multi && discovery == "server") {
    server_address = (inv.server_address.empty() ? inv.Host(inv.server_host).address : inv.server_address) + ":" +
                     std::to_string(inv.server_port);
  }
  const std::string partition =
      "ftc-" + std::to_string(::getpid()) + "-" + std::to_string(bus::WallClockNs() % 1000000007);
  const std::string bin = o.bin_dir.empty() ? ExecutableDir() : o.bin_dir;

  bus::BusOptions bo;
  bo.domain = domain;
  bo.partition = partition;
  bo.discovery = discovery;
  bo.max_participants = max_participants;
  bo.name = "orchestrator";
  if (multi) {
    if (!inv.orchestrator_address.empty()) bo.interfaces = {inv.orchestrator_address};
    bo.initial_peers = inv.Addresses();
    bo.discovery_server = server_address;
  }
  // The discovery server (server mode) lives in its own group: stopped after the agents.
  ProcessGroup infra;
  if (multi && discovery == "server" && !inv.server_host.empty()) {
    const HostSpec& h = inv.Host(inv.server_host);
    ChildProcess c;
    c.name = "discovery-server";
    c.log_path = dir + "/logs/discovery-server.log";
    c.argv = OnHost(&h, {"fast-discovery-server", "-i", "0", "-l", h.address, "-p", std::to_string(inv.server_port)});
    infra.Start(std::move(c));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    infra.Reap();
    if (!infra.children()[0].running)
      throw std::runtime_error("the discovery server on " + h.name + " " + infra.children()[0].ExitDescription() +
                               "; see " + dir + "/logs/discovery-server.log");
  }
  if (multi) {
    // ssh hosts: create the run directory there and copy the scenario.
    for (const auto& h : inv.hosts) {
      if (h.launcher != "ssh") continue;
      const std::string rd = h.run_dir.empty() ? dir : h.run_dir;
      if (RunQuiet(Remote("ssh", h, {h.ssh, "mkdir -p '" + rd + "/records' '" + rd + "/logs'"})) != 0 ||
          RunQuiet(Remote("scp", h, {dir + "/scenario.yaml", h.ssh + ":" + rd + "/scenario.yaml"})) != 0)
        throw std::runtime_error("cannot prepare " + rd + " on " + h.name + " (" + h.ssh + ") over ssh");
    }
  }
  bus::Bus busy(bo);
  auto status = busy.MakeReader<ftc_msgs::AgentStatus>(bus::kStatusTopic, bus::Qos::kStatus, n + 3);
  auto control = busy.MakeWriter<ftc_msgs::RunControl>(bus::kRunControlTopic, bus::Qos::kCommand);

  ProcessGroup group;
  std::vector<AgentView> agents(static_cast<std::size_t>(n) + 2);
  const auto t_launch = Clock::now();
  for (int a = 0; a <= n + 1; ++a) {
    const std::string name = AgentName(a, n);
    const HostSpec* host = multi ? &inv.HostOf(name) : nullptr;
    const std::string host_bin = host != nullptr && !host->bin_dir.empty() ? host->bin_dir : bin;
    const std::string exe = host_bin + "/" + (a == 0 ? "ftc-leader" : (a == n + 1 ? "ftc-plant" : "ftc-follower"));
    if ((host == nullptr || host->launcher != "ssh") && ::access(exe.c_str(), X_OK) != 0)
      throw std::runtime_error("cannot find the agent executable " + exe + " (--bin-dir)");
    const std::string run_dir =
        host != nullptr && host->launcher == "ssh" && !host->run_dir.empty() ? host->run_dir : dir;
    ChildProcess c;
    c.name = name;
    c.log_path = dir + "/logs/" + name + ".log";
    c.argv = {exe,
              "--run-dir",
              run_dir,
              "--mode",
              o.mode,
              "--domain",
              std::to_string(domain),
              "--partition",
              partition,
              "--discovery",
              discovery,
              "--max-participants",
              std::to_string(max_participants),
              "--discovery-timeout",
              std::to_string(o.discovery_timeout_s),
              "--input-timeout",
              std::to_string(2.0 * o.stall_timeout_s + 5.0),
              "--rate",
              std::to_string(o.rate_hz),
              "--stale-after",
              Exact(o.stale_after_s)};
    if (a >= 1 && a <= n) {
      c.argv.push_back("--agent");
      c.argv.push_back(std::to_string(a));
    }
    if (o.heartbeat_period_s > 0.0) c.argv.insert(c.argv.end(), {"--heartbeat-period", Exact(o.heartbeat_period_s)});
    if (o.realtime_priority) c.argv.push_back("--realtime-priority");
    if (host != nullptr) {
      c.argv.insert(c.argv.end(), {"--interface", host->address});
      if (discovery == "peers") {
        for (const auto& addr : inv.Addresses()) c.argv.insert(c.argv.end(), {"--peer", addr});
      }
      if (discovery == "server") c.argv.insert(c.argv.end(), {"--discovery-server", server_address});
      c.argv = OnHost(host, c.argv);
    }
    agents[static_cast<std::size_t>(a)].name = name;
    agents[static_cast<std::size_t>(a)].child = group.children().size();
    group.Start(std::move(c));
  }
  {
    nlohmann::json run{{"domain", domain},
                       {"partition", partition},
                       {"discovery", discovery},
                       {"mode", o.mode},
                       {"orchestrator_pid", ::getpid()}};
    nlohmann::json pids = nlohmann::json::object();
    for (const auto& c : group.children()) pids[c.name] = c.pid;
    run["pids"] = pids;
    WriteJsonAtomic(dir + "/run.json", run);  // for tools that join a running run
  }
  std::fprintf(stderr,
               "ftc run: %d processes (leader, %d followers, plant) on domain %d, partition %s; logs in %s/logs\n",
               n + 2, n, domain, partition.c_str(), dir.c_str());

  enum class Phase { kDiscovering, kRunning, kEnded };
  Phase phase = Phase::kDiscovering;
  std::string failure;
  const long long steps = s.Steps();
  auto last_change = Clock::now();
  long long progress_step = -2;
  double discovery_seconds = 0.0;
  Clock::time_point t_start{};
  auto last_print = Clock::now();
  const bool tty = o.progress && ::isatty(STDERR_FILENO);
  long long seq = 0;
  auto send = [&](bus::Command cmd, std::int64_t t0) {
    ftc_msgs::RunControl m;
    m.command(static_cast<unsigned>(cmd));
    m.t0_ns(t0);
    m.seq(++seq);
    control->Write(m);
  };

  while (phase != Phase::kEnded) {
    busy.WaitUntil(Clock::now() + std::chrono::milliseconds(50), [&] { return !status->empty(); });
    {
      auto lock = busy.Lock();
      while (!status->empty()) {
        const auto& m = status->front().sample;
        if (m.agent() <= static_cast<unsigned>(n + 1)) {
          AgentView& v = agents[m.agent()];
          v.state = static_cast<bus::AgentState>(m.state());
          if (m.step() != v.step) last_change = Clock::now();
          v.step = m.step();
          v.pid = m.pid();
          v.message = m.message();
          v.clock_offset_s = m.clock_offset_s();
          v.seen = true;
          v.last_seen = Clock::now();
        }
        status->PopFront();
      }
    }
    // A process that ended by itself before the run ended.
    for (std::size_t idx : group.Reap()) {
      const ChildProcess& c = group.children()[idx];
      for (auto& v : agents) {
        if (v.child == idx && v.state != bus::AgentState::kDone && failure.empty()) {
          failure = c.name + " (pid " + std::to_string(c.pid) + ") " + c.ExitDescription() +
                    " after reporting period " + std::to_string(v.step) +
                    (v.message.empty() ? "" : "; its last status: " + v.message) + "; see logs/" + c.name + ".log";
        }
      }
    }
    for (const auto& v : agents) {
      if (v.state == bus::AgentState::kFailed && failure.empty()) failure = v.name + " failed: " + v.message;
    }
    if (g_stop_requested.load() && failure.empty()) failure = "interrupted (SIGINT/SIGTERM)";
    if (!failure.empty()) break;

    if (phase == Phase::kDiscovering) {
      bool all_ready = control->Matched() >= n + 2 && status->Matched() >= n + 2;
      for (const auto& v : agents) all_ready = all_ready && v.state == bus::AgentState::kReady;
      if (all_ready) {
        discovery_seconds = Seconds(Clock::now() - t_launch);
        t_start = Clock::now();
        send(bus::Command::kStart, bus::WallClockNs() + 200'000'000);  // real time starts 0.2 s from now
        phase = Phase::kRunning;
        last_change = Clock::now();
        std::fprintf(stderr, "ftc run: every process matched its peers after %.2f s; started\n", discovery_seconds);
      } else if (Seconds(Clock::now() - t_launch) > o.discovery_timeout_s + 5.0) {
        failure = "discovery did not complete within " + std::to_string(o.discovery_timeout_s) + " s:";
        for (const auto& v : agents) {
          if (v.state != bus::AgentState::kReady)
            failure += " " + v.name + " [" + (v.seen ? v.message : "no status received") + "]";
        }
        failure += " (likely causes: a blocked UDP port, another firewall rule, or a process that crashed at start)";
        break;
      }
      continue;
    }
    bool all_done = true;
    long long min_step = steps;
    for (const auto& v : agents) {
      all_done = all_done && v.state == bus::AgentState::kDone;
      min_step = std::min(min_step, v.step);
    }
    if (all_done) {
      phase = Phase::kEnded;
      break;
    }
    if (Seconds(Clock::now() - last_change) > o.stall_timeout_s) {
      // Waiting processes report what they wait for every second; a hung one reports nothing.
      const AgentView* quiet = &agents[0];
      for (const auto& v : agents) {
        if (v.last_seen < quiet->last_seen) quiet = &v;
      }
      const double silent = Seconds(Clock::now() - quiet->last_seen);
      std::string waiting;
      for (const auto& v : agents) {
        if (&v != quiet && !v.message.empty()) waiting += "; " + v.name + ": " + v.message;
      }
      failure = "no progress for " + std::to_string(o.stall_timeout_s) + " s: " + quiet->name + " (pid " +
                std::to_string(quiet->pid) + ") has sent no status for " + std::to_string(silent) + " s after period " +
                std::to_string(quiet->step) + " and is probably hung" + waiting;
      break;
    }
    if (o.progress && Clock::now() - last_print > std::chrono::milliseconds(500) && min_step != progress_step) {
      const double wall = Seconds(Clock::now() - t_start);
      std::fprintf(stderr, "%s[%s] t = %.3f / %.3f s   %.0f periods/s%s", tty ? "\r" : "", o.mode.c_str(),
                   static_cast<double>(std::max(0LL, min_step)) * s.Period(), s.simulation.duration,
                   wall > 0 ? static_cast<double>(std::max(0LL, min_step)) / wall : 0.0, tty ? "   " : "\n");
      last_print = Clock::now();
      progress_step = min_step;
    }
  }
  const double run_seconds = t_start == Clock::time_point{} ? 0.0 : Seconds(Clock::now() - t_start);
  if (tty) std::fprintf(stderr, "\n");
  // Stop everyone: the STOP command first (they finish their lingering), then signals.
  send(bus::Command::kStop, 0);
  if (!group.WaitAll(failure.empty() ? 10.0 : 3.0)) group.TerminateAll(3.0);
  group.Reap();
  infra.TerminateAll(3.0, SIGINT);  // fast-discovery-server removes its /dev/shm segments on SIGINT only
  busy.Shutdown();                  // before `status` and `control` go out of scope
  if (multi) {
    for (const auto& h : inv.hosts) {
      if (h.launcher != "ssh") continue;
      const std::string rd = h.run_dir.empty() ? dir : h.run_dir;
      if (RunQuiet(Remote("scp", h, {h.ssh + ":" + rd + "/records/*", dir + "/records/"})) != 0)
        std::fprintf(stderr, "ftc run: could not collect the records of %s (%s)\n", h.name.c_str(), h.ssh.c_str());
    }
  }

  // Merge what each process recorded.
  const RecordFile leader = ReadRecordFile(dir + "/records/leader.bin");
  std::vector<RecordFile> followers;
  for (int i = 1; i <= n; ++i)
    followers.push_back(ReadRecordFile(dir + "/records/follower-" + std::to_string(i) + ".bin"));
  TrajectoryWriter writer(dir + "/trajectory.csv", s);
  MergeResult merged;
  RecordFile plant_record;
  if (o.mode == "realtime") plant_record = ReadRecordFile(dir + "/records/plant.bin");
  std::string record_error = leader.error;
  for (const auto& f : followers) {
    if (record_error.empty()) record_error = f.error;
  }
  if (record_error.empty() && o.mode == "realtime") record_error = plant_record.error;
  if (!record_error.empty()) {
    merged.problem = record_error;
  } else {
    merged = MergeRecords(s, leader, followers, writer, o.mode == "realtime" ? &plant_record : nullptr);
  }
  writer.Close();
  RunStatus st;
  st.mode = o.mode;
  st.completed = failure.empty() && merged.problem.empty();
  st.reason = !failure.empty() ? failure : merged.problem;
  if (!failure.empty() && !merged.problem.empty()) st.reason += "; records: " + merged.problem;
  st.periods = merged.periods;
  st.wall_seconds = run_seconds;
  nlohmann::json summary = BuildSummary(s, d, writer.metrics(), st);
  summary["distributed"] = {
      {"domain", domain},
      {"partition", partition},
      {"discovery", discovery},
      {"hosts", o.hosts},
      {"discovery_seconds", discovery_seconds},
      {"periods_per_second", run_seconds > 0 ? static_cast<double>(merged.periods) / run_seconds : 0.0}};
  nlohmann::json procs = nlohmann::json::array();
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  for (std::size_t a = 0; a < agents.size(); ++a) {
    const ChildProcess& c = group.children()[agents[a].child];
    std::string where = host;
    if (multi) {
      const HostSpec& h = inv.HostOf(c.name);
      where = h.name + " (" + h.address + ", " + h.launcher + ")";
    }
    procs.push_back({{"name", c.name},
                     {"pid", c.pid},
                     {"host", where},
                     {"exit", c.ExitDescription()},
                     {"last_state", bus::StateName(agents[a].state)},
                     {"last_period", agents[a].step},
                     {"last_message", agents[a].message},
                     {"clock_offset_s", agents[a].clock_offset_s},
                     {"log", "logs/" + c.name + ".log"}});
  }
  if (o.mode == "realtime") {
    // Loop statistics of every process, and the worst process's figures.
    double worst_overrun = 0.0;
    double worst_jitter = 0.0;
    std::string worst_overrun_name;
    std::string worst_jitter_name;
    for (auto& p : procs) {
      std::ifstream in(dir + "/records/" + p["name"].get<std::string>() + ".loop.json");
      if (!in) continue;
      nlohmann::json loop;
      try {
        in >> loop;
      } catch (const std::exception&) {
        continue;
      }
      p["loop"] = loop;
      const double ratio = loop["deadline_overrun_ratio"].get<double>();
      const double jitter = loop["jitter_us"]["p99"].get<double>();
      if (ratio >= worst_overrun) {
        worst_overrun = ratio;
        worst_overrun_name = p["name"];
      }
      if (jitter >= worst_jitter) {
        worst_jitter = jitter;
        worst_jitter_name = p["name"];
      }
    }
    // More than 5 % of periods overran: the machine did not keep up with this many agents at
    // this rate, and the figures describe an overloaded system, not the protocol.
    constexpr double kOverloaded = 0.05;
    summary["loop"] = {{"rate_hz", o.rate_hz},
                       {"deadline_overrun_ratio", worst_overrun},
                       {"deadline_overrun_process", worst_overrun_name},
                       {"jitter_p99_us", worst_jitter},
                       {"jitter_p99_process", worst_jitter_name},
                       {"overloaded", worst_overrun > kOverloaded}};
  }
  summary["processes"] = procs;
  WriteJsonAtomic(dir + "/summary.json", summary);
  std::printf("%s", FormatSettlingTable(summary).c_str());
  if (summary.contains("loop")) {
    std::printf("%-12s %10s %10s %10s %9s %11s %14s %8s %8s\n", "process", "jitter p50", "p99 [us]", "max [us]",
                "overruns", "compute p99", "msg age p99", "late", "missing");
    for (const auto& p : summary["processes"]) {
      if (!p.contains("loop")) continue;
      const auto& l = p["loop"];
      double age = 0.0;
      long long stale = 0;
      long long missing = 0;
      for (const auto& [name, in] : l["inputs"].items()) {
        age = std::max(age, in["age_us"]["p99"].get<double>());
        stale += in["stale"].get<long long>();
        missing += in["missing"].get<long long>();
      }
      std::printf("%-12s %10.1f %10.1f %10.1f %9lld %11.1f %14.1f %8lld %8lld\n", p["name"].get<std::string>().c_str(),
                  l["jitter_us"]["p50"].get<double>(), l["jitter_us"]["p99"].get<double>(),
                  l["jitter_us"]["max"].get<double>(), l["deadline_overruns"].get<long long>(),
                  l["compute_us"]["p99"].get<double>(), age, stale, missing);
    }
    // Scheduling: one line for the whole run, not one per process.
    int refused = 0;
    int processes = 0;
    for (const auto& p : summary["processes"]) {
      if (!p.contains("loop")) continue;
      ++processes;
      if (p["loop"].value("scheduling", std::string()) == "refused") ++refused;
    }
    if (refused > 0)
      std::printf(
          "scheduling: SCHED_FIFO refused for %d of %d processes (needs root or CAP_SYS_NICE): they ran with normal "
          "scheduling, so expect larger jitter\n",
          refused, processes);
    else if (o.realtime_priority)
      std::printf(
          "scheduling: SCHED_FIFO for all %d processes (loop %d, DDS threads %d), memory locked where permitted\n",
          processes, bus::kLoopThreadPriority, bus::kDdsThreadPriority);
    if (summary["loop"]["overloaded"].get<bool>())
      std::printf(
          "WARNING: overloaded: %s overran %.1f %% of its periods; this machine did not keep up with %d followers at "
          "%g Hz, so these figures describe the overload, not the protocol (try a lower --rate)\n",
          summary["loop"]["deadline_overrun_process"].get<std::string>().c_str(),
          100.0 * summary["loop"]["deadline_overrun_ratio"].get<double>(), n, o.rate_hz);
    const auto& ss = summary["steady_state"];
    std::printf(
        "steady state (t >= %.3f s): max |x - x0| = %.3g, |v - v0| = %.3g, |xhat - x0| = %.3g, |vhat - v0| = %.3g\n",
        ss["from"].get<double>(), ss["position"].get<double>(), ss["velocity"].get<double>(),
        ss["position_estimate"].get<double>(), ss["velocity_estimate"].get<double>());
  }
  std::printf("%lld periods in %.2f s (%.0f periods/s), discovery %.2f s; wrote %s/trajectory.csv and summary.json\n",
              merged.periods, run_seconds, run_seconds > 0 ? static_cast<double>(merged.periods) / run_seconds : 0.0,
              discovery_seconds, dir.c_str());
  if (!st.completed) {
    std::fprintf(stderr, "ftc run: stopped early: %s\n", st.reason.c_str());
    return kExitPartial;
  }
  return kExitOk;
}

}  // namespace ftc
