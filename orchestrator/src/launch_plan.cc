#include "ftc/launch_plan.h"

#include "ftc/dds/node.h"
#include "ftc/link_spec.h"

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
  return {exe, "--run-dir", run_dir, "--mode", o.mode, "--domain", std::to_string(p.domain), "--partition", p.partition,
          "--discovery", p.discovery, "--max-participants", std::to_string(p.max_participants), "--discovery-timeout",
          Exact(o.discovery_timeout_s),
          // A lock-step agent gives up on a missing input well after the orchestrator would
          // have named the hung process (stall timeout), so the orchestrator's message wins.
          "--input-timeout", Exact(2.0 * o.stall_timeout_s + 5.0), "--rate", Exact(o.rate_hz), "--stale-after",
          Exact(o.stale_after_s), "--control-lead", std::to_string(o.control_lead)};
}

}  // namespace

namespace {
std::string ServerAddress(const Inventory* inv) {
  if (inv == nullptr || inv->discovery != "server") return "";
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
  if (r.discovery != "auto") return r;
  const bool plain = r.hosts.empty() && r.secure_dir.empty() && (r.naming.empty() || r.naming == "ftc");
  r.discovery = plain && n >= kServerDiscoveryFrom ? "server" : "loopback";
  return r;
}

Inventory LocalServerInventory(int port) {
  Inventory inv;
  inv.discovery = "server";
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

std::string Naming(const RunOptions& o, const Inventory* inv) {
  if (!o.naming.empty()) return o.naming;
  if (inv != nullptr && !inv->naming.empty()) return inv->naming;
  return "ftc";
}

bus::BusOptions OrchestratorBusOptions(const RunOptions& o, const Inventory* inv, int domain,
                                       const std::string& partition, int n) {
  bus::BusOptions bo;
  bo.domain = domain;
  bo.partition = partition;
  bo.discovery = inv != nullptr ? inv->discovery : o.discovery;
  bo.max_participants = n + 8;
  bo.name = "orchestrator";
  bo.naming = Naming(o, inv);
  bo.security_dir = SecureDir(o, inv);
  if (!o.network.empty()) bo.network = ParseLinkModel(o.network);
  if (inv != nullptr) {
    if (!inv->orchestrator_address.empty()) bo.interfaces = {inv->orchestrator_address};
    bo.initial_peers = inv->Addresses();
    bo.discovery_server = ServerAddress(inv);
  }
  return bo;
}

std::optional<PlannedProcess> PlanDiscoveryServer(const Inventory* inv, const std::string& dir) {
  if (inv == nullptr || inv->discovery != "server" || inv->server_host.empty()) return std::nullopt;
  const HostSpec& h = inv->Host(inv->server_host);
  PlannedProcess ds;
  ds.name = "discovery-server";
  ds.log_path = dir + "/logs/discovery-server.log";
  ds.host = &h;
  ds.argv = OnHost(&h, {"fast-discovery-server", "-i", "0", "-l", h.address, "-p", std::to_string(inv->server_port)});
  return ds;
}

LaunchPlan PlanLaunch(const Scenario& s, const RunOptions& o, const Inventory* inv, const std::string& dir,
                      const std::string& bin, int domain, const std::string& partition,
                      const std::string& control_writer) {
  const int n = s.n();
  LaunchPlan p;
  p.domain = domain;
  p.partition = partition;
  p.discovery = inv != nullptr ? inv->discovery : o.discovery;
  p.max_participants = n + 8;
  p.server_address = ServerAddress(inv);
  p.discovery_server = PlanDiscoveryServer(inv, dir);
  p.orchestrator_bus = OrchestratorBusOptions(o, inv, domain, partition, n);
  for (int a = 0; a <= n + 1; ++a) {
    PlannedProcess c;
    c.name = AgentName(a, n);
    c.host = inv != nullptr ? &inv->HostOf(c.name) : nullptr;
    const bool ssh = c.host != nullptr && c.host->launcher == "ssh";
    const std::string host_bin = c.host != nullptr && !c.host->bin_dir.empty() ? c.host->bin_dir : bin;
    c.executable = host_bin + "/" + (a == 0 ? "ftc-leader" : (a == n + 1 ? "ftc-plant" : "ftc-follower"));
    c.remote = ssh;
    c.external = a == n + 1 && o.plant == "external";
    c.log_path = dir + "/logs/" + c.name + ".log";
    const std::string run_dir = ssh && !c.host->run_dir.empty() ? c.host->run_dir : dir;
    c.argv = AgentArgv(c.executable, run_dir, o, p);
    if (a >= 1 && a <= n) c.argv.insert(c.argv.end(), {"--agent", std::to_string(a)});
    if (const auto mute = bus::ParseMute(o.mute_estimate, true); mute && mute->agent == a)
      c.argv.insert(c.argv.end(), {"--mute-estimate", Exact(mute->from_s) + ":" + Exact(mute->to_s)});
    if (o.heartbeat_period_s > 0.0) c.argv.insert(c.argv.end(), {"--heartbeat-period", Exact(o.heartbeat_period_s)});
    if (o.realtime_priority) c.argv.push_back("--realtime-priority");
    if (!o.log_level.empty()) c.argv.insert(c.argv.end(), {"--log-level", o.log_level});
    if (Naming(o, inv) != "ftc") c.argv.insert(c.argv.end(), {"--naming", Naming(o, inv)});
    if (!control_writer.empty()) c.argv.insert(c.argv.end(), {"--control-writer", control_writer});
    if (!o.network.empty()) c.argv.insert(c.argv.end(), {"--network", o.network});
    if (const std::string sd = SecureDir(o, inv); !sd.empty()) {
      // An ssh host holds its own copy (ftc security init --inventory: DIR/hosts/HOST/).
      c.argv.insert(c.argv.end(), {"--secure", ssh && !c.host->security_dir.empty() ? c.host->security_dir : sd});
    }
    if (c.host != nullptr) {
      c.argv.insert(c.argv.end(), {"--interface", c.host->address});
      if (p.discovery == "peers") {
        for (const auto& addr : inv->Addresses()) c.argv.insert(c.argv.end(), {"--peer", addr});
      }
      if (p.discovery == "server") c.argv.insert(c.argv.end(), {"--discovery-server", p.server_address});
      c.argv = OnHost(c.host, c.argv);
    }
    p.agents.push_back(std::move(c));
  }
  return p;
}

}  // namespace ftc
