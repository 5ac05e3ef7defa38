#include "ftc/launch_plan.h"

#include "ftc/cli_checks.h"
#include "ftc/dds/agent_host.h"
#include "ftc/dds/node.h"
#include "ftc/link_spec.h"

#include <algorithm>
#include <cstdio>

namespace ftc {

std::string AgentName(int agent, int n) {
  if (agent == 0) return "leader";
  if (agent == n + 1) return "plant";
  return "follower-" + std::to_string(agent);
}

std::string Exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string ShellQuote(const std::string& word) {
  std::string q = "'";
  for (char ch : word) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

std::string ShellLine(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& a : argv) line += (line.empty() ? "" : " ") + ShellQuote(a);
  return line;
}

std::vector<std::string> OnHost(const HostSpec* h, const std::vector<std::string>& argv) {
  if (h == nullptr || h->launcher == "local") return argv;
  std::vector<std::string> cmd;
  if (h->launcher == "netns") {
    cmd = {"ip", "netns", "exec", h->netns};
    cmd.insert(cmd.end(), argv.begin(), argv.end());
    return cmd;
  }
  // ssh: one shell line on the remote side, each word quoted.
  std::vector<std::string> ssh = {"ssh", "-o", "BatchMode=yes", "-o", "ConnectTimeout=10"};
  ssh.insert(ssh.end(), h->ssh_options.begin(), h->ssh_options.end());
  ssh.push_back(h->ssh);
  ssh.push_back("exec " + ShellLine(argv));
  return ssh;
}

std::vector<std::string> Remote(const char* tool, const HostSpec& h, const std::vector<std::string>& rest) {
  // Not -q: ssh's own message is the reason a user needs when it fails.
  std::vector<std::string> cmd = {tool, "-o", "BatchMode=yes", "-o", "ConnectTimeout=10"};
  cmd.insert(cmd.end(), h.ssh_options.begin(), h.ssh_options.end());
  cmd.insert(cmd.end(), rest.begin(), rest.end());
  return cmd;
}

namespace {

/// The command line every agent gets (before the host's wrapping).
std::vector<std::string> AgentArgv(const std::string& exe, const std::string& run_dir, const RunOptions& o,
                                   const LaunchPlan& p) {
  return {exe, "--run-dir", run_dir, "--mode", EnumName(o.mode), "--domain", std::to_string(p.domain), "--partition",
          p.partition, "--discovery", EnumName(p.discovery), "--max-participants", std::to_string(p.max_participants),
          "--discovery-timeout", Exact(o.discovery_timeout_s),
          // A lock-step agent gives up on a missing input well after the orchestrator would
          // have named the hung process (stall timeout), so the orchestrator's message wins.
          "--input-timeout", Exact(2.0 * o.stall_timeout_s + 5.0), "--rate", Exact(o.rate_hz), "--stale-after",
          Exact(o.stale_after_s), "--control-lead", std::to_string(o.control_lead)};
}

}  // namespace

namespace {
std::string ServerAddress(const Inventory* inv) {
  if (inv == nullptr || inv->discovery != Discovery::kServer) return "";
  return (inv->server_address.empty() ? inv->Host(inv->server_host).address : inv->server_address) + ":" +
         std::to_string(inv->server_port);
}
}  // namespace

std::string SecureDir(const RunOptions& o, const Inventory* inv) {
  if (!o.secure_dir.empty()) return o.secure_dir;
  return inv != nullptr ? inv->security_dir : "";
}

int RosDomain(const char* ros_domain_id) {
  if (ros_domain_id == nullptr || *ros_domain_id == '\0') return 0;
  const std::string text = ros_domain_id;
  std::size_t used = 0;
  int d = -1;
  try {
    d = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || d < 0 || d > 232)
    throw std::invalid_argument("ROS_DOMAIN_ID='" + text + "' is not a DDS domain id in 0..232");
  return d;
}

RunOptions ResolveDiscovery(const RunOptions& o, int n) {
  RunOptions r = o;
  if (r.discovery != Discovery::kAuto) return r;
  const bool plain = r.hosts.empty() && r.secure_dir.empty() && r.naming.value_or(Naming::kFtc) == Naming::kFtc;
  r.discovery = plain && LocalParticipants(n, r.agents_per_process) >= kServerDiscoveryFrom ? Discovery::kServer
                                                                                            : Discovery::kLoopback;
  return r;
}

RunOptions ResolveTransport(const RunOptions& o, const char* profiles_file) {
  RunOptions r = o;
  if (r.transport != Transport::kAuto) return r;
  const bool profile = profiles_file != nullptr && *profiles_file != '\0';
  // Real time keeps UDP: see the header.
  r.transport = r.mode == Mode::kLockstep && r.hosts.empty() && r.network.empty() && r.secure_dir.empty() && !profile
                    ? Transport::kShm
                    : Transport::kUdp;
  return r;
}

RunOptions ResolveRun(const RunOptions& given, int n, const char* profiles_file) {
  return ResolveControlLead(ResolveTransport(ResolveDiscovery(given, n), profiles_file));
}

RunOptions ResolveControlLead(const RunOptions& o) {
  RunOptions r = o;
  const bool modelled = r.mode == Mode::kRealtime && !r.network.empty();  // lock-step has no delay to lead
  r.control_lead = ControlLeadFor(r.control_lead_given, modelled ? r.network : "", 1.0 / r.rate_hz);
  return r;
}

int LocalParticipants(int n, int k) {
  const int per = std::max(1, k);
  return 2 + (n + per - 1) / per;
}

Inventory LocalServerInventory(int port) {
  Inventory inv;
  inv.discovery = Discovery::kServer;
  inv.server_host = "local";
  inv.server_port = port;
  inv.orchestrator_address = "127.0.0.1";
  HostSpec local;
  local.name = "local";
  local.address = "127.0.0.1";
  local.launcher = "local";
  inv.hosts.push_back(local);
  inv.default_host = "local";
  return inv;
}

Naming RunNaming(const RunOptions& o, const Inventory* inv) {
  if (o.naming) return *o.naming;
  if (inv != nullptr && inv->naming) return *inv->naming;
  return Naming::kFtc;
}

bus::BusOptions OrchestratorBusOptions(const RunOptions& o, const Inventory* inv, int domain,
                                       const std::string& partition, int n) {
  bus::BusOptions bo;
  bo.domain = domain;
  bo.partition = partition;
  bo.discovery = inv != nullptr ? inv->discovery : o.discovery;
  bo.max_participants = n + 8;
  bo.name = "orchestrator";
  bo.naming = RunNaming(o, inv);
  bo.security_dir = SecureDir(o, inv);
  if (!o.network.empty()) bo.network = ParseLinkModel(o.network);
  if (inv != nullptr) {
    if (!inv->orchestrator_address.empty()) bo.interfaces = {inv->orchestrator_address};
    bo.initial_peers = inv->Addresses();
    bo.discovery_server = ServerAddress(inv);
  }
  return bo;
}

std::string DiscoveryServerProfile(const std::string& address) {
  std::string whitelist = "<address>127.0.0.1</address>";
  if (address != "127.0.0.1") whitelist += "<address>" + address + "</address>";
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- Written by ftc run for fast-discovery-server -x (docs/dds.md, \"Port mapping and buffers\"). -->\n"
         "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
         "  <profiles>\n"
         "    <transport_descriptors>\n"
         "      <transport_descriptor>\n"
         "        <transport_id>ftc_server_udp</transport_id>\n"
         "        <type>UDPv4</type>\n"
         "        <receiveBufferSize>" +
         std::to_string(bus::kUdpReceiveBufferBytes) +
         "</receiveBufferSize>\n"
         "        <interfaceWhiteList>" +
         whitelist +
         "</interfaceWhiteList>\n"
         "      </transport_descriptor>\n"
         "    </transport_descriptors>\n"
         "    <participant profile_name=\"ftc_discovery_server\" is_default_profile=\"true\">\n"
         "      <rtps>\n"
         "        "
         "<builtin><discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config></builtin>\n"
         "        <userTransports><transport_id>ftc_server_udp</transport_id></userTransports>\n"
         "        <useBuiltinTransports>false</useBuiltinTransports>\n"
         "      </rtps>\n"
         "    </participant>\n"
         "  </profiles>\n"
         "</dds>\n";
}

std::optional<PlannedProcess> PlanDiscoveryServer(const Inventory* inv, const std::string& dir) {
  if (inv == nullptr || inv->discovery != Discovery::kServer || inv->server_host.empty()) return std::nullopt;
  const HostSpec& h = inv->Host(inv->server_host);
  PlannedProcess ds;
  ds.name = "discovery-server";
  ds.log_path = dir + "/logs/discovery-server.log";
  ds.host = &h;
  std::vector<std::string> argv = {"fast-discovery-server",         "-i", "0", "-l", h.address, "-p",
                                   std::to_string(inv->server_port)};
  if (h.launcher != "ssh") {
    ds.config_path = dir + "/discovery-server.xml";
    ds.config_text = DiscoveryServerProfile(h.address);
    argv.insert(argv.end(), {"-x", ds.config_path});
  }
  ds.argv = OnHost(&h, argv);
  return ds;
}

std::vector<std::vector<int>> PackFollowers(int n, const std::vector<int>& k_of,
                                            const std::vector<std::string>& host_of) {
  std::vector<std::vector<int>> groups;
  for (int i = 1; i <= n; ++i) {
    const auto f = static_cast<std::size_t>(i - 1);
    const bool same_host = host_of.empty() || (i > 1 && host_of[f] == host_of[f - 1]);
    if (groups.empty() || static_cast<int>(groups.back().size()) >= k_of[f] || !same_host) groups.emplace_back();
    groups.back().push_back(i);
  }
  return groups;
}

std::vector<std::vector<int>> PackFollowers(int n, int k, const std::vector<std::string>& host_of) {
  return PackFollowers(n, std::vector<int>(static_cast<std::size_t>(n), k), host_of);
}

namespace {

/// What every process of the run takes besides AgentArgv, wrapped for its host.
std::vector<std::string> ProcessArgv(std::vector<std::string> argv, const HostSpec* host, const RunOptions& o,
                                     const Inventory* inv, const LaunchPlan& p, const std::string& control_writer) {
  const bool ssh = host != nullptr && host->launcher == "ssh";
  if (o.heartbeat_period_s > 0.0) argv.insert(argv.end(), {"--heartbeat-period", Exact(o.heartbeat_period_s)});
  if (o.realtime_priority) argv.push_back("--realtime-priority");
  if (!o.log_level.empty()) argv.insert(argv.end(), {"--log-level", o.log_level});
  if (RunNaming(o, inv) != Naming::kFtc) argv.insert(argv.end(), {"--naming", EnumName(RunNaming(o, inv))});
  if (!control_writer.empty()) argv.insert(argv.end(), {"--control-writer", control_writer});
  if (!o.network.empty()) argv.insert(argv.end(), {"--network", o.network});
  if (o.transport != Transport::kUdp) argv.insert(argv.end(), {"--transport", EnumName(o.transport)});
  if (const std::string sd = SecureDir(o, inv); !sd.empty()) {
    // An ssh host holds its own copy (ftc security init --inventory: DIR/hosts/HOST/).
    argv.insert(argv.end(), {"--secure", ssh && !host->security_dir.empty() ? host->security_dir : sd});
  }
  if (host == nullptr) return argv;
  argv.insert(argv.end(), {"--interface", host->address});
  if (p.discovery == Discovery::kPeers) {
    for (const auto& addr : inv->Addresses()) argv.insert(argv.end(), {"--peer", addr});
  }
  if (p.discovery == Discovery::kServer) argv.insert(argv.end(), {"--discovery-server", p.server_address});
  return OnHost(host, argv);
}

/// A process of agents `agents` on `host` running `exe_name` with `extra` arguments.
PlannedProcess PlanProcess(std::string name, const HostSpec* host, const std::string& exe_name,
                           const std::vector<std::string>& extra, const Scenario& s, const RunOptions& o,
                           const Inventory* inv, const std::string& dir, const std::string& bin, const LaunchPlan& p,
                           const std::string& control_writer) {
  PlannedProcess c;
  c.name = std::move(name);
  c.host = host;
  const bool ssh = host != nullptr && host->launcher == "ssh";
  c.executable = (host != nullptr && !host->bin_dir.empty() ? host->bin_dir : bin) + "/" + exe_name;
  c.remote = ssh;
  c.external = c.name == AgentName(s.n() + 1, s.n()) && o.plant == PlantSource::kExternal;
  c.log_path = dir + "/logs/" + c.name + ".log";
  std::vector<std::string> argv = AgentArgv(c.executable, ssh && !host->run_dir.empty() ? host->run_dir : dir, o, p);
  argv.insert(argv.end(), extra.begin(), extra.end());
  // The run key (ftc/dds/run_key.h): on stdin for a process ftc starts (ssh carries it), from
  // RUN_DIR/run.key for an external plant.
  argv.insert(argv.end(), {"--run-key", c.external ? dir + "/run.key" : "-"});
  c.argv = ProcessArgv(argv, host, o, inv, p, control_writer);
  return c;
}

}  // namespace

LaunchPlan PlanLaunch(const Scenario& s, const RunOptions& o, const Inventory* inv, const std::string& dir,
                      const std::string& bin, int domain, const std::string& partition,
                      const std::string& control_writer) {
  if (o.transport == Transport::kAuto || (inv == nullptr && o.discovery == Discovery::kAuto))
    throw std::logic_error("PlanLaunch takes resolved options (ResolveRun)");
  const int n = s.n();
  LaunchPlan p;
  p.domain = domain;
  p.partition = partition;
  p.discovery = inv != nullptr ? inv->discovery : o.discovery;
  p.max_participants = n + 8;
  p.server_address = ServerAddress(inv);
  p.discovery_server = PlanDiscoveryServer(inv, dir);
  p.orchestrator_bus = OrchestratorBusOptions(o, inv, domain, partition, n);
  const auto mute = bus::ParseMute(o.mute_estimate, true);
  for (int a = 0; a <= n + 1; ++a) {
    const std::string name = AgentName(a, n);
    std::vector<std::string> extra;
    if (a >= 1 && a <= n) extra = {"--agent", std::to_string(a)};
    if (mute && mute->agent == a)
      extra.insert(extra.end(), {"--mute-estimate", Exact(mute->from_s) + ":" + Exact(mute->to_s)});
    const char* exe = a == 0 ? "ftc-leader" : (a == n + 1 ? "ftc-plant" : "ftc-follower");
    p.agents.push_back(PlanProcess(name, inv != nullptr ? &inv->HostOf(name) : nullptr, exe, extra, s, o, inv, dir, bin,
                                   p, control_writer));
  }
  p.process_of.assign(static_cast<std::size_t>(n) + 2, 0);
  auto add = [&p](PlannedProcess proc, std::vector<int> agents) {
    for (int a : agents) p.process_of[static_cast<std::size_t>(a)] = p.processes.size();
    p.processes.push_back(std::move(proc));
    p.hosted.push_back(std::move(agents));
  };
  // Followers per process: --agents-per-process everywhere, else each host's own (inventory).
  std::vector<int> k_of;
  std::vector<std::string> host_of;
  for (int i = 1; i <= n; ++i) {
    const HostSpec* h = p.agents[static_cast<std::size_t>(i)].host;
    k_of.push_back(o.agents_per_process > 1 || h == nullptr ? o.agents_per_process : h->agents_per_process);
    host_of.push_back(h != nullptr ? h->name : "");
  }
  if (*std::max_element(k_of.begin(), k_of.end()) <= 1) {
    for (int a = 0; a <= n + 1; ++a) add(p.agents[static_cast<std::size_t>(a)], {a});
    return p;
  }
  add(p.agents.front(), {0});
  for (const std::vector<int>& group : PackFollowers(n, k_of, host_of)) {
    const std::vector<int>& agents = group;
    std::vector<std::string> extra = {"--agents", bus::FormatAgentList(agents, n)};
    if (mute && std::find(agents.begin(), agents.end(), mute->agent) != agents.end())  // follower I of the host
      extra.insert(extra.end(), {"--mute-estimate", o.mute_estimate});
    add(PlanProcess(bus::HostName(agents, n), p.agents[static_cast<std::size_t>(agents.front())].host, "ftc-agents",
                    extra, s, o, inv, dir, bin, p, control_writer),
        agents);
  }
  add(p.agents.back(), {n + 1});
  return p;
}

}  // namespace ftc
