#include "ftc/run_conflicts.h"

#include <gtest/gtest.h>

#include <functional>

namespace ftc {
namespace {

struct Case {
  const char* name;
  std::function<void(RunOptions&, Scenario&, Inventory&)> set;
  bool with_inventory;
  std::vector<const char*> named;  ///< both sides of the conflict, and the reason's key words
};

// Every conflict names both of its sides; each case breaks exactly one rule.
TEST(RunConflicts, EachConflictNamesBothSides) {
  const std::vector<Case> cases = {
      {"lead in lock-step",
       [](RunOptions& o, Scenario&, Inventory&) { o.control_lead_given = 2; },
       false,
       {"--control-lead 2", "--mode lockstep"}},
      {"mute in lock-step",
       [](RunOptions& o, Scenario&, Inventory&) { o.mute_estimate = "2:0.1:0.2"; },
       false,
       {"--mute-estimate 2:0.1:0.2", "--mode lockstep"}},
      {"continue in lock-step",
       [](RunOptions& o, Scenario&, Inventory&) { o.on_agent_loss = AgentLossPolicy::kContinue; },
       false,
       {"--on-agent-loss continue", "--mode lockstep"}},
      {"shm across hosts",
       [](RunOptions& o, Scenario&, Inventory&) {
         o.transport = Transport::kShm;
         o.hosts = "inv.yaml";
       },
       false,
       {"--transport shm", "--hosts inv.yaml", "one machine"}},
      {"shm under the link model",
       [](RunOptions& o, Scenario&, Inventory&) {
         o.transport = Transport::kShm;
         o.network = "loss=0.1";
       },
       false,
       {"--transport shm", "--network loss=0.1", "UDP datagrams"}},
      {"shm with multicast",
       [](RunOptions& o, Scenario&, Inventory&) {
         o.transport = Transport::kShm;
         o.discovery = Discovery::kMulticast;
       },
       false,
       {"--transport shm", "--discovery multicast"}},
      {"agent hosts and continue",
       [](RunOptions& o, Scenario&, Inventory&) {
         o.mode = Mode::kRealtime;
         o.agents_per_process = 5;
         o.on_agent_loss = AgentLossPolicy::kContinue;
       },
       false,
       {"--agents-per-process 5", "--on-agent-loss continue"}},
      {"inventory hosts and secure",
       [](RunOptions& o, Scenario&, Inventory& inv) {
         o.secure_dir = "/keys";
         inv.hosts = {{"h", "127.0.0.1", "local", "", "", "", "", {}, ""}};
         inv.hosts[0].agents_per_process = 3;
       },
       true,
       {"the inventory's agents_per_process", "--secure"}},
      {"mute out of range",
       [](RunOptions& o, Scenario&, Inventory&) {
         o.mode = Mode::kRealtime;
         o.mute_estimate = "9:0.1:0.2";
       },
       false,
       {"--mute-estimate 9:0.1:0.2", "N = 5", "out of range"}},
  };
  for (const Case& c : cases) {
    RunOptions o;
    Scenario s = PaperExample();
    Inventory inv;
    c.set(o, s, inv);
    const auto e = RunConflicts(o, o, s, c.with_inventory ? &inv : nullptr);
    ASSERT_EQ(e.size(), 1u) << c.name << ": " << (e.empty() ? "none" : e[0] + (e.size() > 1 ? " | " + e[1] : ""));
    for (const char* word : c.named) EXPECT_NE(e[0].find(word), std::string::npos) << c.name << ": " << e[0];
  }
}

// Going on without a lost follower composes with agents in R^d and with a switching graph: the
// remaining graph is judged on every phase still to come, and each axis's gain conditions.
TEST(RunConflicts, ContinueInTheSpaceAndOnASwitchingGraphIsNoConflict) {
  RunOptions o;
  o.mode = Mode::kRealtime;
  o.on_agent_loss = AgentLossPolicy::kContinue;
  Scenario s = PaperExample();
  s.extra_axes.resize(2);
  EXPECT_TRUE(RunConflicts(o, o, s, nullptr).empty());
  s = PaperExample();
  s.graph.schedule.push_back({0.5, {{1, 2}, {2, 3}, {3, 4}, {4, 5}}, {1.0, 0.0, 0.0, 0.0, 0.0}});
  EXPECT_TRUE(RunConflicts(o, o, s, nullptr).empty());
}

TEST(RunConflicts, EveryConflictComesInOnePass) {
  RunOptions o;
  o.control_lead_given = 1;
  o.mute_estimate = "1:0:1";
  o.transport = Transport::kShm;
  o.network = "loss=0.01";
  Scenario s = PaperExample();
  EXPECT_EQ(RunConflicts(o, o, s, nullptr).size(), 3u);  // lead and mute in lock-step, shm under the model
  RunOptions fine;
  EXPECT_TRUE(RunConflicts(fine, fine, s, nullptr).empty());
}

}  // namespace
}  // namespace ftc
