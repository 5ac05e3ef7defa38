#include "ftc/inventory.h"

#include <filesystem>

#include <arpa/inet.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <set>
#include <stdexcept>

#include "ftc/scenario_yaml.h"
#include "yaml_checks.h"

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

/// Reads an inventory, collecting every error with its key and line.
class InventoryReader {
 public:
  InventoryReader(std::string path, int n) : path_(std::move(path)), n_(n) {}

  Inventory Read(const YAML::Node& root) {
    Inventory inv;
    yaml::FindDuplicateKeys(root, "", path_, &errors);
    if (!yaml::CheckKeys(root, "(top level)", {"dds", "orchestrator", "security", "hosts", "placement"}, path_,
                         &errors))
      return inv;
    if (const auto d = root["dds"]) ReadDds(d, &inv);
    if (const auto o = root["orchestrator"]) {
      if (yaml::CheckKeys(o, "orchestrator", {"address"}, path_, &errors) && o["address"]) {
        inv.orchestrator_address = Str(o["address"], "orchestrator.address");
        if (!IsIpv4(inv.orchestrator_address))
          Err("orchestrator.address", o["address"], "not an IPv4 address: '" + inv.orchestrator_address + "'");
      }
    }
    if (const auto sec = root["security"]) {
      // Relative to the inventory file, like every path a user writes in it.
      const std::filesystem::path p = Str(sec, "security");
      inv.security_dir =
          p.empty() || p.is_absolute() ? p.string() : (std::filesystem::path(path_).parent_path() / p).string();
      if (!inv.security_dir.empty() && !std::filesystem::is_directory(inv.security_dir))
        Err("security", sec, "not a directory: '" + inv.security_dir + "' (make it with `ftc security init`)");
    }
    const auto hosts = root["hosts"];
    if (!hosts || !hosts.IsMap() || hosts.size() == 0) {
      Err("hosts", hosts ? hosts : root, "expected a mapping of host name -> {address, launcher, ...}");
    } else {
      for (const auto& kv : hosts) inv.hosts.push_back(ReadHost(kv.first.Scalar(), kv.second));
    }
    ReadPlacement(root["placement"], root, &inv);
    CheckReferences(root, inv);
    return inv;
  }

  std::vector<std::string> errors;

 private:
  void Err(const std::string& key, const YAML::Node& node, const std::string& what) {
    errors.push_back(path_ + ": " + key + ": " + what + yaml::LineOf(node));
  }
  std::string Str(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) {
      Err(key, n, "expected a string");
      return "";
    }
    return n.Scalar();
  }
  int Int(const YAML::Node& n, const std::string& key, int lo, int hi) {
    int v = lo;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, v) || v < lo || v > hi) {
      Err(key, n,
          "expected a whole number " + std::to_string(lo) + ".." + std::to_string(hi) +
              (n.IsScalar() ? ", got '" + n.Scalar() + "'" : ""));
      return lo;
    }
    return v;
  }

  void ReadDds(const YAML::Node& d, Inventory* inv) {
    if (!yaml::CheckKeys(d, "dds", {"domain", "discovery", "server", "naming"}, path_, &errors)) return;
    if (d["naming"]) inv->naming = Choice<Naming>(d["naming"], "dds.naming");
    if (d["domain"]) inv->domain = Int(d["domain"], "dds.domain", 0, 232);
    if (d["discovery"]) {
      // loopback is a single machine's, and auto ftc run's own choice: neither is an inventory's.
      if (const auto v = Choice<Discovery>(d["discovery"], "dds.discovery", {Discovery::kAuto, Discovery::kLoopback}))
        inv->discovery = *v;
    }
    if (const auto s = d["server"]) {
      if (yaml::CheckKeys(s, "dds.server", {"host", "address", "port"}, path_, &errors)) {
        if (s["host"]) inv->server_host = Str(s["host"], "dds.server.host");
        if (s["address"]) {
          inv->server_address = Str(s["address"], "dds.server.address");
          if (!IsIpv4(inv->server_address))
            Err("dds.server.address", s["address"], "not an IPv4 address: '" + inv->server_address + "'");
        }
        if (s["port"]) inv->server_port = Int(s["port"], "dds.server.port", 1, 65535);
      }
    }
    if (inv->discovery == Discovery::kServer && inv->server_host.empty() && inv->server_address.empty())
      Err("dds.server", d, "discovery 'server' needs server.host (started by ftc) or server.address (existing)");
  }

  /// The enum spelled by scalar `n` at `key`, but none of `except`; nullopt (the error noted)
  /// when it is not one.
  template <typename E>
  std::optional<E> Choice(const YAML::Node& n, const std::string& key, const std::vector<E>& except = {}) {
    const std::string allowed = EnumChoices<E>(", ", except);
    if (!n.IsScalar()) {
      Err(key, n, "must be one of " + allowed);
      return std::nullopt;
    }
    const std::string& text = n.Scalar();
    const std::optional<E> e = ParseEnum<E>(text);
    if (!e || std::find(except.begin(), except.end(), *e) != except.end()) {
      Err(key, n, "must be one of " + allowed + ", got '" + text + "'");
      return std::nullopt;
    }
    return e;
  }

  HostSpec ReadHost(const std::string& name, const YAML::Node& v) {
    HostSpec h;
    h.name = name;
    const std::string key = "hosts." + name;
    if (!yaml::CheckKeys(v, key,
                         {"address", "launcher", "netns", "ssh", "bin_dir", "run_dir", "ssh_options", "security_dir",
                          "agents_per_process"},
                         path_, &errors))
      return h;
    if (!v["address"]) {
      Err(key + ".address", v, "missing");
    } else {
      h.address = Str(v["address"], key + ".address");
      if (!h.address.empty() && !IsIpv4(h.address))
        Err(key + ".address", v["address"], "not an IPv4 address: '" + h.address + "'");
    }
    // No launcher given is "local"; a misspelt key is an unknown key above, not a silent local.
    if (v["launcher"]) h.launcher = Str(v["launcher"], key + ".launcher");
    if (v["netns"]) h.netns = Str(v["netns"], key + ".netns");
    if (v["ssh"]) h.ssh = Str(v["ssh"], key + ".ssh");
    if (v["bin_dir"]) h.bin_dir = Str(v["bin_dir"], key + ".bin_dir");
    if (v["run_dir"]) h.run_dir = Str(v["run_dir"], key + ".run_dir");
    if (v["security_dir"]) h.security_dir = Str(v["security_dir"], key + ".security_dir");
    if (v["agents_per_process"])
      h.agents_per_process = Int(v["agents_per_process"], key + ".agents_per_process", 1, kMaxFollowers);
    if (const auto o = v["ssh_options"]) {
      if (!o.IsSequence()) {
        Err(key + ".ssh_options", o, "expected a list, e.g. [-i, /path/key]");
      } else {
        for (std::size_t i = 0; i < o.size(); ++i)
          h.ssh_options.push_back(Str(o[i], key + ".ssh_options[" + std::to_string(i + 1) + "]"));
      }
    }
    if (h.launcher != "local" && h.launcher != "netns" && h.launcher != "ssh")
      Err(key + ".launcher", v["launcher"], "must be local, netns or ssh, got '" + h.launcher + "'");
    if (h.launcher == "netns" && h.netns.empty()) Err(key + ".netns", v, "launcher netns needs the namespace name");
    if (h.launcher == "ssh" && h.ssh.empty()) Err(key + ".ssh", v, "launcher ssh needs [user@]host");
    if (h.launcher != "netns" && !h.netns.empty())
      Err(key + ".netns", v["netns"], "only a host with launcher netns takes a namespace");
    if (h.launcher != "ssh" && !h.security_dir.empty())
      Err(key + ".security_dir", v["security_dir"], "only a host with launcher ssh has a directory of its own");
    if (h.launcher != "ssh" && (!h.ssh.empty() || !h.ssh_options.empty()))
      Err(key + ".ssh", v["ssh"] ? v["ssh"] : v["ssh_options"], "only a host with launcher ssh takes ssh settings");
    return h;
  }

  void ReadPlacement(const YAML::Node& p, const YAML::Node& root, Inventory* inv) {
    if (!p) return;
    if (!yaml::CheckKeys(p, "placement", {"leader", "plant", "followers", "default"}, path_, &errors)) return;
    for (const char* k : {"leader", "plant"}) {
      if (p[k]) inv->placement[k] = Str(p[k], std::string("placement.") + k);
    }
    if (p["default"]) inv->default_host = Str(p["default"], "placement.default");
    if (const auto f = p["followers"]) {
      if (!f.IsMap()) {
        Err("placement.followers", f, "expected a mapping follower index -> host, e.g. {1: h2}");
      } else {
        for (const auto& kv : f) {
          const std::string key = "placement.followers." + kv.first.Scalar();
          int i = 0;
          if (!YAML::convert<int>::decode(kv.first, i) || i < 1 || i > n_) {
            Err(key, kv.first,
                "follower index out of range 1.." + std::to_string(n_) +
                    " (the scenario has N = " + std::to_string(n_) + ")");
            continue;
          }
          inv->placement["follower-" + std::to_string(i)] = Str(kv.second, key);
          lines_["follower-" + std::to_string(i)] = kv.second;
        }
      }
    }
    for (const char* k : {"leader", "plant"})
      if (p[k]) lines_[k] = p[k];
    (void)root;
  }

  void CheckReferences(const YAML::Node& root, const Inventory& inv) {
    std::set<std::string> names;
    for (const auto& h : inv.hosts) names.insert(h.name);
    for (const auto& [agent, host] : inv.placement) {
      if (names.count(host) == 0) {
        const auto it = lines_.find(agent);
        Err("placement." + agent, it != lines_.end() ? it->second : root["placement"], "unknown host '" + host + "'");
      }
    }
    const auto placement = root["placement"];
    if (!inv.default_host.empty() && names.count(inv.default_host) == 0)
      Err("placement.default", placement["default"], "unknown host '" + inv.default_host + "'");
    if (!inv.server_host.empty() && names.count(inv.server_host) == 0)
      Err("dds.server.host", root["dds"]["server"]["host"], "unknown host '" + inv.server_host + "'");
    std::vector<std::string> agents = {"leader", "plant"};
    for (int i = 1; i <= n_; ++i) agents.push_back("follower-" + std::to_string(i));
    for (const auto& a : agents) {
      if (inv.placement.count(a) == 0 && inv.default_host.empty())
        Err("placement", placement ? placement : root, a + " is not placed (and there is no placement.default)");
    }
  }

  std::string path_;
  int n_;
  std::map<std::string, YAML::Node> lines_;  ///< agent -> the node that placed it
};

}  // namespace

Inventory LoadInventory(const std::string& path, int n) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ScenarioError({path + ": cannot read the inventory: " + e.what()}, "invalid inventory");
  }
  InventoryReader r(path, n);
  Inventory inv;
  try {
    inv = r.Read(root);
  } catch (const YAML::Exception& e) {
    r.errors.push_back(path + ": " + e.what());
  }
  if (!r.errors.empty()) throw ScenarioError(r.errors, "invalid inventory");
  return inv;
}

}  // namespace ftc
