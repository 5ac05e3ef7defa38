// The launch plan: which processes, with which command lines, for local, netns and ssh hosts.
// Shell quoting is checked against /bin/sh itself, the independent judge of what a word is.
#include "ftc/launch_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>

namespace ftc {
namespace {

/// The value of option `flag` in argv ("" when absent).
std::string Arg(const std::vector<std::string>& argv, const std::string& flag) {
  const auto it = std::find(argv.begin(), argv.end(), flag);
  return it == argv.end() || it + 1 == argv.end() ? "" : *(it + 1);
}

TEST(LaunchPlan, LocalRunStartsLeaderFollowersAndPlantWithTheRunsSettings) {
  const Scenario s = PaperExample();
  RunOptions o;
  o.stale_after_s = 1e-7;
  o.heartbeat_period_s = 0.25;
  const LaunchPlan p = PlanLaunch(s, ResolveRun(o, s.n(), nullptr), nullptr, "/runs/a", "/opt/ftc/bin", 17, "ftc-1-2");
  ASSERT_EQ(p.agents.size(), 7u);
  EXPECT_EQ(p.agents[0].name, "leader");
  EXPECT_EQ(p.agents[3].name, "follower-3");
  EXPECT_EQ(p.agents[6].name, "plant");
  EXPECT_EQ(p.agents[0].argv[0], "/opt/ftc/bin/ftc-leader");
  EXPECT_EQ(p.agents[3].argv[0], "/opt/ftc/bin/ftc-follower");
  EXPECT_EQ(p.agents[6].argv[0], "/opt/ftc/bin/ftc-plant");
  EXPECT_EQ(Arg(p.agents[3].argv, "--agent"), "3");
  EXPECT_EQ(Arg(p.agents[0].argv, "--agent"), "");
  for (const auto& a : p.agents) {
    EXPECT_EQ(Arg(a.argv, "--domain"), "17");
    EXPECT_EQ(Arg(a.argv, "--partition"), "ftc-1-2");
    EXPECT_EQ(Arg(a.argv, "--run-dir"), "/runs/a");
    EXPECT_EQ(Arg(a.argv, "--max-participants"), "13");                 // N + 8
    EXPECT_EQ(Arg(a.argv, "--stale-after"), "9.9999999999999995e-08");  // every digit of 1e-7
    EXPECT_EQ(Arg(a.argv, "--heartbeat-period"), "0.25");
    EXPECT_EQ(Arg(a.argv, "--input-timeout"), "45");  // 2 x 20 s stall timeout + 5 s
    EXPECT_EQ(a.log_path, "/runs/a/logs/" + a.name + ".log");
    EXPECT_FALSE(a.remote);
  }
  EXPECT_FALSE(p.discovery_server.has_value());
  EXPECT_EQ(p.orchestrator_bus.discovery, Discovery::kLoopback);
  EXPECT_EQ(p.orchestrator_bus.domain, 17);
}

Inventory ThreeHosts() {
  Inventory inv;
  inv.discovery = Discovery::kServer;
  inv.server_host = "h1";
  inv.hosts = {{"h1", "10.0.0.1", "netns", "ftc-h1", "", "", "", {}, ""},
               {"h2", "10.0.0.2", "ssh", "", "me@h2", "/usr/local/bin", "/var/run/ftc", {"-i", "key"}, ""}};
  inv.placement = {{"leader", "h1"}, {"plant", "h1"}};
  inv.default_host = "h2";
  return inv;
}

TEST(LaunchPlan, InventoryPlacesAgentsOnNetnsAndSshHosts) {
  const Scenario s = PaperExample();
  RunOptions o;
  const Inventory inv = ThreeHosts();
  const LaunchPlan p = PlanLaunch(s, ResolveRun(o, s.n(), nullptr), &inv, "/runs/a", "/opt/ftc/bin", 9, "part");
  ASSERT_TRUE(p.discovery_server.has_value());
  EXPECT_EQ(p.server_address, "10.0.0.1:11811");
  const std::vector<std::string> ds = p.discovery_server->argv;
  EXPECT_EQ(std::vector<std::string>(ds.begin(), ds.begin() + 5),
            (std::vector<std::string>{"ip", "netns", "exec", "ftc-h1", "fast-discovery-server"}));
  EXPECT_EQ(Arg(ds, "-x"), "/runs/a/discovery-server.xml");  // a namespace shares this file system
  EXPECT_NE(p.discovery_server->config_text.find("<address>10.0.0.1</address>"), std::string::npos);
  // The leader on h1 (netns): wrapped in `ip netns exec`, on h1's interface.
  const auto& leader = p.agents[0].argv;
  EXPECT_EQ(std::vector<std::string>(leader.begin(), leader.begin() + 5),
            (std::vector<std::string>{"ip", "netns", "exec", "ftc-h1", "/opt/ftc/bin/ftc-leader"}));
  EXPECT_EQ(Arg(leader, "--interface"), "10.0.0.1");
  EXPECT_EQ(Arg(leader, "--discovery-server"), "10.0.0.1:11811");
  // Follower 2 on h2 (ssh): one remote shell line with h2's bin and run directories.
  const PlannedProcess& f2 = p.agents[2];
  EXPECT_TRUE(f2.remote);
  EXPECT_EQ(f2.argv[0], "ssh");
  EXPECT_EQ(Arg(f2.argv, "-i"), "key");
  EXPECT_EQ(f2.argv[f2.argv.size() - 2], "me@h2");
  const std::string& line = f2.argv.back();
  EXPECT_EQ(line.rfind("exec '/usr/local/bin/ftc-follower' '--run-dir' '/var/run/ftc'", 0), 0u) << line;
  EXPECT_NE(line.find("'--agent' '2'"), std::string::npos) << line;
  EXPECT_EQ(f2.log_path, "/runs/a/logs/follower-2.log");  // logs are kept here, where ssh's output lands
}

// `ftc run --discovery server` without an inventory: a Discovery Server on 127.0.0.1 at the
// given port, every agent a local process whitelisted to 127.0.0.1 and pointed at it.
TEST(LaunchPlan, ALocalDiscoveryServerStaysOnLoopback) {
  const Scenario s = PaperExample();
  RunOptions o;
  const Inventory inv = LocalServerInventory(40123);
  const LaunchPlan p = PlanLaunch(s, ResolveRun(o, s.n(), nullptr), &inv, "/runs/a", "/opt/ftc/bin", 9, "part");
  ASSERT_TRUE(p.discovery_server.has_value());
  EXPECT_EQ(p.discovery_server->argv, (std::vector<std::string>{"fast-discovery-server", "-i", "0", "-l", "127.0.0.1",
                                                                "-p", "40123", "-x", "/runs/a/discovery-server.xml"}));
  // Its profile (written to the run directory before the start): a SERVER, on UDP whitelisted
  // to loopback, with the receive buffer that kept 100 clients' discovery from being dropped.
  EXPECT_EQ(p.discovery_server->config_path, "/runs/a/discovery-server.xml");
  const std::string& xml = p.discovery_server->config_text;
  EXPECT_NE(xml.find("<discoveryProtocol>SERVER</discoveryProtocol>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<receiveBufferSize>4194304</receiveBufferSize>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>"), std::string::npos)
      << xml;
  EXPECT_EQ(p.discovery, Discovery::kServer);
  for (const PlannedProcess& a : p.agents) {
    EXPECT_EQ(a.argv[0].rfind("/opt/ftc/bin/ftc-", 0), 0u) << a.argv[0];  // started here, not over ssh or netns
    EXPECT_EQ(Arg(a.argv, "--interface"), "127.0.0.1") << a.name;
    EXPECT_EQ(Arg(a.argv, "--discovery-server"), "127.0.0.1:40123") << a.name;
    EXPECT_EQ(Arg(a.argv, "--discovery"), "server") << a.name;
  }
}

// ftc run's default, --transport auto: shared memory for lock-step on this machine alone; UDP
// where shared memory cannot reach (hosts), would bypass the link model (--network), is not
// what a secure run or a user's XML profile chose, or costs real time its first periods.
TEST(LaunchPlan, AutoTransportIsSharedMemoryForLockstepOnThisMachineOnly) {
  RunOptions o;
  o.transport = Transport::kAuto;
  EXPECT_EQ(ResolveTransport(o, nullptr).transport, Transport::kShm);
  EXPECT_EQ(ResolveTransport(o, "").transport, Transport::kShm);  // FASTRTPS_DEFAULT_PROFILES_FILE= (empty)
  EXPECT_EQ(ResolveTransport(o, "udp-only.xml").transport, Transport::kUdp);
  for (auto change : std::vector<void (*)(RunOptions&)>{
           [](RunOptions& r) { r.mode = Mode::kRealtime; }, [](RunOptions& r) { r.hosts = "inventory.yaml"; },
           [](RunOptions& r) { r.network = "loss=0.01"; }, [](RunOptions& r) { r.secure_dir = "sec"; }}) {
    RunOptions r = o;
    change(r);
    EXPECT_EQ(ResolveTransport(r, nullptr).transport, Transport::kUdp);
  }
  RunOptions given = o;
  given.transport = Transport::kUdp;
  EXPECT_EQ(ResolveTransport(given, nullptr).transport, Transport::kUdp);  // a given transport is kept
  given.transport = Transport::kShm;
  given.mode = Mode::kRealtime;
  EXPECT_EQ(ResolveTransport(given, nullptr).transport, Transport::kShm);
}

// --control-lead auto: a real-time run over a modelled network leads by the smallest D with
// (D + 0.35) h above delay + jitter (realtime::AutoControlLead); lock-step and a run without a
// model do not lead; a number given is kept, and one that would be wrong is refused elsewhere
// (RunConflict).
TEST(LaunchPlan, AutoControlLeadCoversTheModelledDelayInRealTimeOnly) {
  RunOptions o;
  o.mode = Mode::kRealtime;
  o.rate_hz = 1000.0;
  o.network = "delay=1ms,jitter=0.5ms";
  EXPECT_EQ(ResolveControlLead(o).control_lead, 2);  // 1.5 ms: (1 + 0.35) ms is short, 2.35 ms is not
  o.rate_hz = 100.0;
  o.network = "delay=20ms,jitter=10ms,loss=0.05";
  EXPECT_EQ(ResolveControlLead(o).control_lead, 3);  // 30 ms: 2.35 periods short, 3.35 not
  o.network = "loss=0.05";
  EXPECT_EQ(ResolveControlLead(o).control_lead, 0);
  o.network = "";
  EXPECT_EQ(ResolveControlLead(o).control_lead, 0);
  RunOptions lockstep = o;
  lockstep.mode = Mode::kLockstep;
  lockstep.network = "delay=20ms";
  EXPECT_EQ(ResolveControlLead(lockstep).control_lead, 0);
  RunOptions given = o;
  given.network = "delay=20ms,jitter=10ms";
  given.control_lead_given = 1;
  EXPECT_EQ(ResolveControlLead(given).control_lead, 1);
}

// ftc run's default, --discovery auto: a local Discovery Server from 52 processes (50 followers
// one per process), simple discovery on loopback below (agent hosts: a handful of processes),
// and never where a server cannot serve (hosts, security, ROS 2).
TEST(LaunchPlan, AutoDiscoveryTakesAServerFromFiftyTwoProcesses) {
  RunOptions o;
  o.discovery = Discovery::kAuto;
  EXPECT_EQ(ResolveDiscovery(o, 49).discovery, Discovery::kLoopback);
  EXPECT_EQ(ResolveDiscovery(o, 50).discovery, Discovery::kServer);
  RunOptions packed = o;
  packed.agents_per_process = 25;
  EXPECT_EQ(ResolveDiscovery(packed, 50).discovery, Discovery::kLoopback);  // 4 processes
  packed.agents_per_process = 100;
  EXPECT_EQ(ResolveDiscovery(packed, 200).discovery, Discovery::kLoopback);
  packed.agents_per_process = 2;
  EXPECT_EQ(ResolveDiscovery(packed, 99).discovery, Discovery::kServer);    // 2 + ceil(99 / 2) = 52 processes
  EXPECT_EQ(ResolveDiscovery(packed, 98).discovery, Discovery::kLoopback);  // 51
  EXPECT_EQ(LocalParticipants(99, 2), 52);
  EXPECT_EQ(LocalParticipants(98, 2), 51);
  EXPECT_EQ(LocalParticipants(5, 0), 7);
  RunOptions hosts = o;
  hosts.hosts = "inventory.yaml";
  EXPECT_EQ(ResolveDiscovery(hosts, 200).discovery, Discovery::kLoopback);  // the inventory's dds.discovery decides
  RunOptions secure = o;
  secure.secure_dir = "sec";
  EXPECT_EQ(ResolveDiscovery(secure, 200).discovery, Discovery::kLoopback);
  RunOptions ros = o;
  ros.naming = Naming::kRos2;
  EXPECT_EQ(ResolveDiscovery(ros, 200).discovery, Discovery::kLoopback);
  RunOptions given = o;
  given.discovery = Discovery::kMulticast;
  EXPECT_EQ(ResolveDiscovery(given, 200).discovery, Discovery::kMulticast);
}

/// What /bin/sh makes of a line: its words, one per line, via printf.
std::string ShellWords(const std::string& line) {
  const std::string cmd = "printf '%s\\n' " + line;
  std::string out;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (f == nullptr) return "popen failed";
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), f) != nullptr) out += buf.data();
  ::pclose(f);
  return out;
}

// --agents-per-process K: followers K to an ftc-agents process, each group on one machine, the
// leader and the plant alone; with K = 1 the processes are the agents' own.
TEST(LaunchPlan, AgentsPerProcessPacksFollowersIntoHosts) {
  EXPECT_EQ(PackFollowers(5, 2), (std::vector<std::vector<int>>{{1, 2}, {3, 4}, {5}}));
  EXPECT_EQ(PackFollowers(5, 5), (std::vector<std::vector<int>>{{1, 2, 3, 4, 5}}));
  EXPECT_EQ(PackFollowers(3, 1), (std::vector<std::vector<int>>{{1}, {2}, {3}}));
  // A change of machine starts a new group, however few the previous one has.
  EXPECT_EQ(PackFollowers(5, 4, {"a", "a", "b", "b", "a"}), (std::vector<std::vector<int>>{{1, 2}, {3, 4}, {5}}));

  const Scenario s = PaperExample();
  RunOptions o;
  o.heartbeat_period_s = 0.25;
  const LaunchPlan one = PlanLaunch(s, ResolveRun(o, s.n(), nullptr), nullptr, "/runs/a", "/opt/ftc/bin", 17, "p");
  ASSERT_EQ(one.processes.size(), 7u);
  for (std::size_t a = 0; a < 7; ++a) {
    EXPECT_EQ(one.processes[a].argv, one.agents[a].argv);
    EXPECT_EQ(one.process_of[a], a);
  }
  o.agents_per_process = 2;
  const LaunchPlan p = PlanLaunch(s, ResolveRun(o, s.n(), nullptr), nullptr, "/runs/a", "/opt/ftc/bin", 17, "p");
  ASSERT_EQ(p.processes.size(), 5u);  // leader, 1-2, 3-4, 5, plant
  EXPECT_EQ(p.processes[0].name, "leader");
  EXPECT_EQ(p.processes[1].name, "agents-1-2");
  EXPECT_EQ(p.processes[3].name, "agents-5");
  EXPECT_EQ(p.processes[4].name, "plant");
  EXPECT_EQ(p.hosted[2], (std::vector<int>{3, 4}));
  EXPECT_EQ(p.process_of, (std::vector<std::size_t>{0, 1, 1, 2, 2, 3, 4}));
  const auto& host = p.processes[2].argv;
  EXPECT_EQ(host[0], "/opt/ftc/bin/ftc-agents");
  EXPECT_EQ(Arg(host, "--agents"), "3-4");
  EXPECT_EQ(Arg(host, "--agent"), "");
  EXPECT_EQ(Arg(host, "--domain"), "17");
  EXPECT_EQ(Arg(host, "--heartbeat-period"), "0.25");
  EXPECT_EQ(p.processes[2].log_path, "/runs/a/logs/agents-3-4.log");
  EXPECT_EQ(p.processes[0].argv, one.agents[0].argv);  // the leader's own, unchanged
  // --mute-estimate I:FROM:TO goes, as given, to the one host that runs follower I.
  o.mode = Mode::kRealtime;
  o.mute_estimate = "3:1:1.5";
  const LaunchPlan m = PlanLaunch(s, ResolveRun(o, s.n(), nullptr), nullptr, "/runs/a", "/opt/ftc/bin", 17, "p");
  EXPECT_EQ(Arg(m.processes[1].argv, "--mute-estimate"), "");
  EXPECT_EQ(Arg(m.processes[2].argv, "--mute-estimate"), "3:1:1.5");  // agents-3-4
  EXPECT_EQ(Arg(m.processes[3].argv, "--mute-estimate"), "");
}

// An inventory host's agents_per_process packs the followers it runs; the hosts keep their
// launcher (here ssh: the ftc-agents command line is one remote shell line).
TEST(LaunchPlan, AnInventoryHostPacksItsOwnFollowers) {
  const Scenario s = PaperExample();
  RunOptions o;
  Inventory inv = ThreeHosts();
  inv.hosts[1].agents_per_process = 2;  // h2, where followers 1-5 run (the default host)
  const LaunchPlan p = PlanLaunch(s, ResolveRun(o, s.n(), nullptr), &inv, "/runs/a", "/opt/ftc/bin", 9, "part");
  ASSERT_EQ(p.processes.size(), 5u);
  EXPECT_EQ(p.hosted[1], (std::vector<int>{1, 2}));
  EXPECT_EQ(p.hosted[3], (std::vector<int>{5}));
  const PlannedProcess& host = p.processes[1];
  EXPECT_TRUE(host.remote);
  EXPECT_EQ(host.argv[0], "ssh");
  EXPECT_EQ(host.argv.back().rfind("exec '/usr/local/bin/ftc-agents' '--run-dir' '/var/run/ftc'", 0), 0u)
      << host.argv.back();
  EXPECT_NE(host.argv.back().find("'--agents' '1-2'"), std::string::npos) << host.argv.back();
  EXPECT_EQ(p.processes[0].argv, p.agents[0].argv);  // the leader on h1 (netns), alone
}

TEST(LaunchPlan, ShellQuotingSurvivesQuotesSpacesAndDollars) {
  const std::vector<std::string> words = {"plain", "two words", "it's", "'", "$HOME", "a\"b", "`date`", ""};
  std::string expected;
  for (const auto& w : words) expected += w + "\n";
  EXPECT_EQ(ShellWords(ShellLine(words)), expected);
}

TEST(RosDomain, ReadsRosDomainIdAndNamesABadOne) {
  EXPECT_EQ(RosDomain(nullptr), 0);  // ROS 2's default
  EXPECT_EQ(RosDomain(""), 0);
  EXPECT_EQ(RosDomain("42"), 42);
  EXPECT_EQ(RosDomain("232"), 232);
  for (const char* bad : {"seven", "-1", "233", "4x"}) {
    try {
      RosDomain(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("ROS_DOMAIN_ID='") + bad + "'"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ftc
