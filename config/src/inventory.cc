#include "ftc/inventory.h"

#include <arpa/inet.h>
#include <yaml-cpp/yaml.h>

#include <set>
#include <stdexcept>

#include "ftc/scenario_yaml.h"

namespace ftc {

const HostSpec& Inventory::Host(const std::string& name) const {
  for (const auto& h : hosts) {
    if (h.name == name) return h;
  }
  throw std::invalid_argument("no host named '" + name + "' in the inventory");
}

const HostSpec& Inventory::HostOf(const std::string& agent) const {
  const auto it = placement.find(agent);
  return Host(it != placement.end() ? it->second : default_host);
}

std::vector<std::string> Inventory::Addresses() const {
  std::vector<std::string> a;
  for (const auto& h : hosts) a.push_back(h.address);
  if (!orchestrator_address.empty()) a.push_back(orchestrator_address);
  return a;
}

namespace {
bool IsIpv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}
std::string Line(const YAML::Node& n) {
  return n.Mark().line >= 0 ? " (line " + std::to_string(n.Mark().line + 1) + ")" : "";
}
}  // namespace

Inventory LoadInventory(const std::string& path, int n) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ScenarioError({path + ": cannot read the inventory: " + e.what()});
  }
  std::vector<std::string> errors;
  auto err = [&](const std::string& key, const YAML::Node& node, const std::string& what) {
    errors.push_back(path + ": " + key + ": " + what + Line(node));
  };
  Inventory inv;
  if (!root.IsMap()) throw ScenarioError({path + ": expected a mapping with dds, hosts and placement"});
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "dds" && k != "hosts" && k != "placement" && k != "orchestrator")
      err(k, kv.first, "unknown key (dds, orchestrator, hosts, placement)");
  }
  try {
    if (const auto d = root["dds"]) {
      if (d["domain"]) inv.domain = d["domain"].as<int>();
      if (inv.domain > 232) err("dds.domain", d["domain"], "must be 0..232");
      if (d["discovery"]) inv.discovery = d["discovery"].as<std::string>();
      if (inv.discovery != "multicast" && inv.discovery != "peers" && inv.discovery != "server")
        err("dds.discovery", d["discovery"], "must be multicast, peers or server");
      if (const auto s = d["server"]) {
        if (s["host"]) inv.server_host = s["host"].as<std::string>();
        if (s["address"]) inv.server_address = s["address"].as<std::string>();
        if (s["port"]) inv.server_port = s["port"].as<int>();
      }
      if (inv.discovery == "server" && inv.server_host.empty() && inv.server_address.empty())
        err("dds.server", d, "discovery 'server' needs server.host (started by ftc) or server.address (existing)");
    }
    if (const auto o = root["orchestrator"]) {
      if (o["address"]) inv.orchestrator_address = o["address"].as<std::string>();
      if (!inv.orchestrator_address.empty() && !IsIpv4(inv.orchestrator_address))
        err("orchestrator.address", o["address"], "not an IPv4 address");
    }
    const auto hosts = root["hosts"];
    if (!hosts || !hosts.IsMap() || hosts.size() == 0) {
      err("hosts", root, "expected a mapping of host name -> {address, launcher, ...}");
    } else {
      for (const auto& kv : hosts) {
        HostSpec h;
        h.name = kv.first.as<std::string>();
        const auto& v = kv.second;
        const std::string key = "hosts." + h.name;
        if (!v["address"])
          err(key + ".address", v, "missing");
        else
          h.address = v["address"].as<std::string>();
        if (!h.address.empty() && !IsIpv4(h.address))
          err(key + ".address", v["address"], "not an IPv4 address: '" + h.address + "'");
        if (v["launcher"]) h.launcher = v["launcher"].as<std::string>();
        if (v["netns"]) h.netns = v["netns"].as<std::string>();
        if (v["ssh"]) h.ssh = v["ssh"].as<std::string>();
        if (v["bin_dir"]) h.bin_dir = v["bin_dir"].as<std::string>();
        if (v["run_dir"]) h.run_dir = v["run_dir"].as<std::string>();
        if (v["ssh_options"]) {
          if (!v["ssh_options"].IsSequence())
            err(key + ".ssh_options", v["ssh_options"], "expected a list, e.g. [-i, /path/key]");
          else
            for (const auto& opt : v["ssh_options"]) h.ssh_options.push_back(opt.as<std::string>());
        }
        if (h.launcher != "local" && h.launcher != "netns" && h.launcher != "ssh")
          err(key + ".launcher", v["launcher"], "must be local, netns or ssh");
        if (h.launcher == "netns" && h.netns.empty()) err(key + ".netns", v, "launcher netns needs the namespace name");
        if (h.launcher == "ssh" && h.ssh.empty()) err(key + ".ssh", v, "launcher ssh needs [user@]host");
        inv.hosts.push_back(h);
      }
    }
    std::set<std::string> names;
    for (const auto& h : inv.hosts) names.insert(h.name);
    if (const auto p = root["placement"]) {
      for (const auto& kv : p) {
        const std::string k = kv.first.as<std::string>();
        if (k == "followers") {
          for (const auto& f : kv.second)
            inv.placement["follower-" + f.first.as<std::string>()] = f.second.as<std::string>();
        } else if (k == "default") {
          inv.default_host = kv.second.as<std::string>();
        } else if (k == "leader" || k == "plant") {
          inv.placement[k] = kv.second.as<std::string>();
        } else {
          err("placement." + k, kv.first, "unknown key (leader, plant, followers, default)");
        }
      }
    }
    for (const auto& [agent, host] : inv.placement) {
      if (names.count(host) == 0) err("placement." + agent, root["placement"], "unknown host '" + host + "'");
    }
    if (!inv.default_host.empty() && names.count(inv.default_host) == 0)
      err("placement.default", root["placement"], "unknown host '" + inv.default_host + "'");
    if (!inv.server_host.empty() && names.count(inv.server_host) == 0)
      err("dds.server.host", root["dds"], "unknown host '" + inv.server_host + "'");
    std::vector<std::string> agents = {"leader", "plant"};
    for (int i = 1; i <= n; ++i) agents.push_back("follower-" + std::to_string(i));
    for (const auto& a : agents) {
      if (inv.placement.count(a) == 0 && inv.default_host.empty())
        err("placement", root, a + " is not placed (and there is no placement.default)");
    }
  } catch (const YAML::Exception& e) {
    errors.push_back(path + ": " + e.what());
  }
  if (!errors.empty()) throw ScenarioError(errors);
  return inv;
}

}  // namespace ftc
