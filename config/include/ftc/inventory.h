#pragma once
// Inventory files (YAML): where each agent of a topology runs, how to reach each host, and the
// run's DDS settings. See deploy/README.md and deploy/inventories/.
//
//   dds:
//     domain: 7                       # optional; default derived from the orchestrator's pid
//     discovery: multicast            # multicast | peers | server
//     server: {host: h1, port: 11811} # server: start fast-discovery-server on host h1
//     # server: {address: 10.0.0.9, port: 11811}   # or use an existing one
//   orchestrator: {address: 10.0.0.1} # the orchestrator's own interface
//   security: /etc/ftc/keys           # optional: DDS Security (ftc security init), as --secure
//   hosts:
//     h1: {address: 10.0.0.1, launcher: netns, netns: ftc-h1}
//     h2: {address: 10.0.0.2, launcher: ssh, ssh: user@h2, bin_dir: /usr/local/bin, run_dir: /var/lib/ftc/run}
//   placement: {leader: h1, plant: h1, followers: {1: h2, 2: h2}, default: h2}

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ftc/modes.h"

namespace ftc {

struct HostSpec {
  std::string name;
  std::string address;                   ///< IPv4 address of the host's DDS interface
  std::string launcher = "local";        ///< local | netns | ssh
  std::string netns;                     ///< netns: the namespace name
  std::string ssh;                       ///< ssh: [user@]host
  std::string bin_dir;                   ///< where ftc-* are on that host (default: beside ftc)
  std::string run_dir;                   ///< ssh: run directory on that host (default: same path)
  std::vector<std::string> ssh_options;  ///< ssh: options for both ssh and scp (-i KEY, -o NAME=VALUE)
  std::string security_dir;              ///< ssh: the DDS Security directory on that host (default: the same path)
  /// Followers of this host per process (ftc-agents, docs/processes.md "Agent hosts"); 1: each
  /// its own. `ftc run --agents-per-process K` overrides it on every host.
  int agents_per_process = 1;
};

struct Inventory {
  int domain = -1;
  Discovery discovery = Discovery::kMulticast;  ///< `dds.discovery`: multicast | peers | server
  std::optional<Naming> naming;                 ///< `dds.naming` (unset: not given)
  std::string server_host;                      ///< start the discovery server on this host
  std::string server_address;                   ///< or use an existing server at this address
  int server_port = 11811;
  std::string orchestrator_address;
  std::string security_dir;  ///< `security: DIR`: every run with this inventory is secure (docs/security.md)
  std::vector<HostSpec> hosts;
  std::map<std::string, std::string> placement;  ///< "leader", "plant", "follower-3" -> host
  std::string default_host;

  [[nodiscard]] const HostSpec& HostOf(const std::string& agent) const;
  [[nodiscard]] const HostSpec& Host(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> Addresses() const;
};

/// Parses and validates (hosts exist, addresses are IPv4, launchers known, every agent of an
/// N-follower run placed). Throws ScenarioError naming the key.
Inventory LoadInventory(const std::string& path, int n_followers);

}  // namespace ftc
