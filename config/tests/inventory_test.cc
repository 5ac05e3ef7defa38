// Inventory files: what each key does, and every mistake named with its key and line in one
// pass (an unknown key, a misspelt launcher key, a duplicate key, a follower out of range).
#include "ftc/inventory.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "ftc/scenario_yaml.h"

namespace ftc {
namespace {

std::string Write(const std::string& text) {
  static int count = 0;
  const auto path = std::filesystem::temp_directory_path() /
                    ("ftc-inv-" + std::to_string(::getpid()) + "-" + std::to_string(++count) + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

std::string InventoryErrorsOf(const std::string& text, int n = 5) {
  const std::string path = Write(text);
  try {
    LoadInventory(path, n);
  } catch (const ScenarioError& e) {
    std::filesystem::remove(path);
    return e.what();
  }
  std::filesystem::remove(path);
  return "";
}

constexpr const char* kGood =
    "dds: {discovery: peers, domain: 7}\n"
    "orchestrator: {address: 10.0.0.1}\n"
    "hosts:\n"
    "  h1: {address: 10.0.0.1, launcher: netns, netns: ftc-h1}\n"
    "  h2: {address: 10.0.0.2, launcher: ssh, ssh: me@h2, bin_dir: /opt/ftc, run_dir: /var/ftc, ssh_options: [-i, k]}\n"
    "placement: {leader: h1, plant: h1, followers: {1: h2, 2: h2}, default: h1}\n";

TEST(Inventory, ReadsHostsPlacementAndDds) {
  const std::string path = Write(kGood);
  const Inventory inv = LoadInventory(path, 5);
  std::filesystem::remove(path);
  EXPECT_EQ(inv.domain, 7);
  EXPECT_EQ(inv.discovery, Discovery::kPeers);
  ASSERT_EQ(inv.hosts.size(), 2u);
  EXPECT_EQ(inv.Host("h2").ssh, "me@h2");
  EXPECT_EQ(inv.Host("h2").ssh_options, (std::vector<std::string>{"-i", "k"}));
  EXPECT_EQ(inv.Host("h1").launcher, "netns");
  EXPECT_EQ(inv.HostOf("follower-2").name, "h2");
  EXPECT_EQ(inv.HostOf("follower-5").name, "h1");  // the default
  EXPECT_EQ(inv.Addresses(), (std::vector<std::string>{"10.0.0.1", "10.0.0.2", "10.0.0.1"}));
}

// agents_per_process: how many of a host's followers share a process (ftc-agents).
TEST(Inventory, AHostSaysHowManyFollowersShareAProcess) {
  const std::string path = Write(
      "hosts:\n  h1: {address: 10.0.0.1, agents_per_process: 3}\n  h2: {address: 10.0.0.2}\nplacement: {default: "
      "h1}\n");
  const Inventory inv = LoadInventory(path, 5);
  std::filesystem::remove(path);
  EXPECT_EQ(inv.Host("h1").agents_per_process, 3);
  EXPECT_EQ(inv.Host("h2").agents_per_process, 1);  // not given: each follower its own process
  const std::string e = InventoryErrorsOf(
      "hosts:\n  h1: {address: 10.0.0.1, agents_per_process: 0}\n  h2: {address: 10.0.0.2, agents_per_process: "
      "two}\nplacement: {default: h1}\n");
  EXPECT_NE(e.find("hosts.h1.agents_per_process: expected a whole number 1..1000, got '0'"), std::string::npos) << e;
  EXPECT_NE(e.find("hosts.h2.agents_per_process: expected a whole number 1..1000, got 'two'"), std::string::npos) << e;
}

TEST(Inventory, AMisspeltLauncherKeyIsAnErrorNotALocalHost) {
  const std::string e = InventoryErrorsOf(
      "hosts:\n  h1: {address: 10.0.0.1}\n  h2: {address: 10.0.0.2, lancher: ssh, ssh: me@h2}\nplacement: {default: "
      "h1}\n");
  EXPECT_NE(e.find("hosts.h2.lancher: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("(line 3)"), std::string::npos) << e;
  EXPECT_NE(e.find("hosts.h2.ssh: only a host with launcher ssh takes ssh settings"), std::string::npos) << e;
}

TEST(Inventory, UnknownKeysEverywhereAreErrors) {
  const std::string e = InventoryErrorsOf(
      "dds: {discovery: peers, domian: 3}\norchestrator: {adress: 10.0.0.1}\nhosts:\n  h1: {address: 10.0.0.1, "
      "colour: red}\nplacement: {default: h1, lader: h1}\nextra: 1\n");
  for (const char* key : {"dds.domian", "orchestrator.adress", "hosts.h1.colour", "placement.lader", "extra"})
    EXPECT_NE(e.find(std::string(key) + ": unknown key"), std::string::npos) << key << "\n" << e;
}

TEST(Inventory, DuplicateKeysAreErrorsWithBothLines) {
  const std::string e = InventoryErrorsOf(
      "hosts:\n  h1: {address: 10.0.0.1}\n  h1: {address: 10.0.0.9}\nplacement:\n  default: h1\n  default: h1\n");
  EXPECT_NE(e.find("hosts: key 'h1' given twice (lines 2 and 3)"), std::string::npos) << e;
  EXPECT_NE(e.find("placement: key 'default' given twice (lines 5 and 6)"), std::string::npos) << e;
}

TEST(Inventory, FollowersOutOfRangeAreErrors) {
  const std::string e = InventoryErrorsOf(
      "hosts:\n  h1: {address: 10.0.0.1}\nplacement: {default: h1, followers: {0: h1, 9: h1, 3: h1}}\n", 5);
  EXPECT_NE(e.find("placement.followers.0: follower index out of range 1..5"), std::string::npos) << e;
  EXPECT_NE(e.find("placement.followers.9: follower index out of range 1..5"), std::string::npos) << e;
  EXPECT_EQ(e.find("placement.followers.3"), std::string::npos) << e;
}

TEST(Inventory, EveryErrorInOnePass) {
  const std::string e = InventoryErrorsOf(
      "dds: {discovery: gossip, domain: 300}\nhosts:\n  h1: {address: 10.0.0.300, launcher: rsh}\n  h2: {launcher: "
      "netns}\nplacement: {leader: h7}\n",
      2);
  for (const char* what : {"dds.discovery: must be one of multicast, peers, server, got 'gossip'",
                           "dds.domain: expected a whole number 0..232, got '300'",
                           "hosts.h1.address: not an IPv4 address: '10.0.0.300'", "hosts.h1.launcher: must be local",
                           "hosts.h2.address: missing", "hosts.h2.netns: launcher netns needs the namespace name",
                           "placement.leader: unknown host 'h7'", "plant is not placed", "follower-2 is not placed"})
    EXPECT_NE(e.find(what), std::string::npos) << what << "\n" << e;
}

TEST(ScenarioYaml, DuplicateKeysAreErrors) {
  try {
    ParseScenario("simulation:\n  dt: 1.0e-5\n  dt: 1.0e-4\n", "dup.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("dup.yaml: simulation: key 'dt' given twice (lines 2 and 3)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ftc

namespace ftc {
namespace {
// The inventories shipped in deploy/ stay valid (each places the paper's 5 followers).
TEST(Inventory, TheShippedInventoriesAreValid) {
  int seen = 0;
  for (const auto& f : std::filesystem::directory_iterator(FTC_DEPLOY_DIR "/inventories")) {
    EXPECT_NO_THROW(LoadInventory(f.path().string(), 5)) << f.path();
    ++seen;
  }
  EXPECT_GE(seen, 4);
}
}  // namespace
}  // namespace ftc

// --network SPEC (link_spec.h).
#include "ftc/link_spec.h"

namespace ftc {
namespace {

TEST(LinkSpec, ReadsFractionsPercentagesAndSeeds) {
  EXPECT_DOUBLE_EQ(ParseLinkModel("loss=0.01").loss, 0.01);
  const LinkModel m = ParseLinkModel("loss=5%,seed=42");
  EXPECT_DOUBLE_EQ(m.loss, 0.05);
  EXPECT_EQ(m.seed, 42u);
  const LinkModel back = ParseLinkModel(FormatLinkModel(m));
  EXPECT_EQ(back.loss, m.loss);
  EXPECT_EQ(back.seed, m.seed);
}

TEST(LinkSpec, ReadsDelaysInTheirUnits) {
  const LinkModel m = ParseLinkModel("delay=20ms,jitter=10ms,loss=5%");
  EXPECT_DOUBLE_EQ(m.delay_s, 0.020);
  EXPECT_DOUBLE_EQ(m.jitter_s, 0.010);
  EXPECT_DOUBLE_EQ(ParseLinkModel("delay=500us").delay_s, 500e-6);
  EXPECT_DOUBLE_EQ(ParseLinkModel("delay=0.25").delay_s, 0.25);
  EXPECT_DOUBLE_EQ(ParseLinkModel("delay=1.5s").delay_s, 1.5);
  const LinkModel back = ParseLinkModel(FormatLinkModel(m));
  EXPECT_EQ(back.delay_s, m.delay_s);
  EXPECT_EQ(back.jitter_s, m.jitter_s);
  EXPECT_EQ(back.loss, m.loss);
}

TEST(LinkSpec, NamesEveryBadKeyAtOnce) {
  try {
    ParseLinkModel("loss=1.5,seed=-3,delay=20 ms,latency=3");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    ASSERT_EQ(e.errors().size(), 4u);
    EXPECT_NE(e.errors()[0].find("loss: 1.5 loses every datagram"), std::string::npos) << e.errors()[0];
    EXPECT_NE(e.errors()[1].find("seed: expected a non-negative integer, got '-3'"), std::string::npos);
    EXPECT_NE(e.errors()[2].find("delay: expected a duration >= 0 such as 20ms"), std::string::npos) << e.errors()[2];
    EXPECT_NE(e.errors()[3].find("unknown key 'latency'"), std::string::npos);
  }
  EXPECT_THROW(ParseLinkModel("delay=1ms,jitter=2ms"), ScenarioError);  // would be negative
  EXPECT_THROW(ParseLinkModel("delay=-1ms"), ScenarioError);
  EXPECT_THROW(ParseLinkModel("loss=abc"), ScenarioError);
  EXPECT_THROW(ParseLinkModel("loss=-0.1"), ScenarioError);
}

// --control-lead: D covers the largest one-way delay when (D + 0.35) h exceeds it (the follower
// sends by 0.85 h, the plant takes until 0.2 h into period k + D + 1: docs/dds.md, "Delay").
// By hand: 100 Hz, 20 + 10 ms: 2.35 x 10 ms = 23.5 < 30 <= 33.5, so D = 3; 1 kHz, 1 + 0.5 ms:
// 1.35 < 1.5 < 2.35, so D = 2; a 1 s delay at 100 Hz needs 100 and gets the cap, 6.
TEST(ControlLead, AutoCoversTheLargestDelayAndANumberIsTaken) {
  EXPECT_EQ(ControlLeadFor(std::nullopt, "delay=20ms,jitter=10ms,loss=5%", 0.01), 3);
  EXPECT_EQ(ControlLeadFor(std::nullopt, "delay=1ms,jitter=0.5ms", 0.001), 2);
  EXPECT_EQ(ControlLeadFor(std::nullopt, "delay=2ms", 0.01), 0);  // 0.35 x 10 ms = 3.5 ms > 2 ms
  EXPECT_EQ(ControlLeadFor(std::nullopt, "delay=1s", 0.01), 6);
  EXPECT_EQ(ControlLeadFor(std::nullopt, "loss=5%", 0.01), 0);  // no delay
  EXPECT_EQ(ControlLeadFor(std::nullopt, "", 0.01), 0);         // no model
  EXPECT_EQ(ControlLeadFor(4, "delay=1s", 0.01), 4);
  EXPECT_EQ(ControlLeadFor(0, "", 0.01), 0);
}

TEST(ControlLead, NamesTheFlagAndTheRangeOfABadValue) {
  for (const char* bad : {"7", "-1", "abc", "", "2.5", "3x"}) {
    EXPECT_NE(ControlLeadError(bad).find("must be auto or a whole number of periods from 0 to 6, got '" +
                                         std::string(bad) + "'"),
              std::string::npos)
        << bad;
    try {
      (void)ParseControlLead(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.errors().at(0).rfind("--control-lead: ", 0), 0u) << e.errors().at(0);
    }
  }
  EXPECT_EQ(ControlLeadError("auto"), "");
  EXPECT_EQ(ControlLeadError("6"), "");
  EXPECT_EQ(ParseControlLead("auto"), std::nullopt);
  EXPECT_EQ(ParseControlLead("6"), 6);
  EXPECT_THROW((void)ControlLeadFor(std::nullopt, "latency=3", 0.01), ScenarioError);  // the model's own error
}

}  // namespace
}  // namespace ftc
