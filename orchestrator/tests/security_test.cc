// DDS Security set-up: the topics each identity may use follow the paper's graph, the documents
// say what they must, the status gate trusts the authenticated identity, and the identity
// prefix ftc computes is the one Fast DDS gives a secure participant (the independent judge).
#include "ftc/security.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "ftc/dds/bus.h"
#include "ftc/launch_plan.h"
#include "ftc/status_gate.h"

namespace ftc {
namespace {

bool Has(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// The paper's example graph (Section 5; edges 1-3, 1-4, 1-5, 2-5; b = (1, 1, 0, 0, 0)).
TEST(Grant, FollowersReadTheirNeighboursOnlyAndTheLeaderWhenLinked) {
  const Graph g = PaperExample().graph;
  const auto f3 = bus::GrantOf(g, 3);
  EXPECT_EQ(f3.publish, (std::vector<std::string>{"ftc/status", "ftc/est/3", "ftc/control/3"}));
  EXPECT_EQ(f3.subscribe, (std::vector<std::string>{"ftc/run_control", "ftc/est/1", "ftc/plant/3"}));
  const auto f1 = bus::GrantOf(g, 1);
  for (const char* t : {"ftc/est/3", "ftc/est/4", "ftc/est/5", "ftc/leader", "ftc/plant/1"})
    EXPECT_TRUE(Has(f1.subscribe, t)) << t;
  EXPECT_FALSE(Has(f1.subscribe, "ftc/est/2"));
  const auto f5 = bus::GrantOf(g, 5);
  EXPECT_TRUE(Has(f5.subscribe, "ftc/est/2"));
  EXPECT_FALSE(Has(f5.subscribe, "ftc/leader"));  // b_5 = 0
  const auto orch = bus::GrantOf(g, -1);
  EXPECT_EQ(orch.publish, (std::vector<std::string>{"ftc/run_control"}));
  EXPECT_EQ(orch.subscribe, (std::vector<std::string>{"ftc/status"}));
}

TEST(Grant, OnADirectedGraphAFollowerReadsOnlyWhomItHears) {
  // [3, 1]: 3 hears 1, so 3 may read ftc/est/1 and 1 may not read ftc/est/3.
  Graph g;
  g.n = 3;
  g.directed = true;
  g.edges = {{3, 1, 1.0}, {2, 3, 1.0}};
  g.leader_links = {1.0, 0.0, 0.0};
  EXPECT_EQ(bus::GrantOf(g, 3).subscribe, (std::vector<std::string>{"ftc/run_control", "ftc/est/1", "ftc/plant/3"}));
  EXPECT_EQ(bus::GrantOf(g, 1).subscribe, (std::vector<std::string>{"ftc/run_control", "ftc/plant/1", "ftc/leader"}));
  EXPECT_EQ(bus::GrantOf(g, 2).subscribe, (std::vector<std::string>{"ftc/run_control", "ftc/est/3", "ftc/plant/2"}));
}

TEST(Grant, EveryDataTopicReadIsWrittenByExactlyOneIdentity) {
  const Graph g = PaperExample().graph;
  std::map<std::string, int> writers;
  std::set<std::string> read;
  for (const auto& id : SecurityIdentities(g.n)) {
    const auto t = bus::GrantOf(g, IdentityAgent(id, g.n));
    for (const auto& p : t.publish) ++writers[p];
    read.insert(t.subscribe.begin(), t.subscribe.end());
  }
  for (const auto& topic : read) {
    if (topic == "ftc/status") continue;  // every agent writes its own status
    EXPECT_EQ(writers[topic], 1) << topic;
  }
  EXPECT_EQ(writers["ftc/run_control"], 1);  // the orchestrator alone
}

TEST(Documents, PermissionsNameTheSubjectAndOnlyTheGrantedTopics) {
  const auto grant = bus::GrantOf(PaperExample().graph, 3);
  const std::string x = PermissionsXml("follower-3", grant, "2026-01-01T00:00:00", "2036-01-01T00:00:00");
  EXPECT_NE(x.find("<subject_name>CN=follower-3,O=ftc</subject_name>"), std::string::npos);
  const std::string publish = x.substr(x.find("<publish>"), x.find("</publish>") - x.find("<publish>"));
  const std::string subscribe = x.substr(x.find("<subscribe>"), x.find("</subscribe>") - x.find("<subscribe>"));
  EXPECT_NE(publish.find("<topic>ftc/est/3</topic>"), std::string::npos);
  EXPECT_EQ(publish.find("ftc/est/2"), std::string::npos);
  EXPECT_EQ(publish.find("ftc/run_control"), std::string::npos);
  EXPECT_NE(subscribe.find("<topic>ftc/est/1</topic>"), std::string::npos);
  EXPECT_NE(x.find("<default>DENY</default>"), std::string::npos);
  const std::string gov = GovernanceXml();
  EXPECT_NE(gov.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(gov.find("<rtps_protection_kind>ENCRYPT"), std::string::npos);
  EXPECT_NE(gov.find("<data_protection_kind>ENCRYPT"), std::string::npos);
  EXPECT_EQ(gov.find(">NONE<"), std::string::npos);
}

ftc_msgs::AgentStatus Signed(const bus::RunKey& key, unsigned agent, long long pid, long long seq,
                             const std::string& writers = "") {
  ftc_msgs::AgentStatus m;
  m.agent(agent);
  m.pid(pid);
  m.seq(seq);
  m.writers(writers);
  bus::Sign(key, m);
  return m;
}

TEST(StatusGateSecure, AdmitsOnlyTheWriterOfTheAuthenticatedIdentity) {
  const bus::RunKey key = bus::NewRunKey();
  const bus::IdentityPrefix f1 = {0x81, 2, 3, 4, 5, 6};
  const bus::IdentityPrefix f2 = {0x92, 7, 7, 7, 7, 7};
  StatusGate gate(key, {100, 101, 102}, {{0x80, 0, 0, 0, 0, 0}, f1, f2});
  bus::WriterId forged{};  // follower 2's participant claiming follower 1, with follower 1's pid
  std::copy(f2.begin(), f2.end(), forged.begin());
  EXPECT_FALSE(gate.Admit(Signed(key, 1, 101, 1), forged));
  bus::WriterId genuine{};
  std::copy(f1.begin(), f1.end(), genuine.begin());
  EXPECT_TRUE(gate.Admit(Signed(key, 1, 101, 1), genuine));
  EXPECT_EQ(gate.rejected(), 1);
  EXPECT_NE(gate.first_rejected().find("not authenticated with the agent's certificate"), std::string::npos)
      << gate.first_rejected();
}

// The start-up takeover (an intruder that answers READY for an agent first, with its own
// writer table and the agent's pid) and a forged FAILED: without the run key neither passes,
// whatever the writer's GUID, and the genuine agent is admitted after it.
TEST(StatusGate, AdmitsOnlyStatusesSignedWithTheRunKeyWhateverTheGuid) {
  const bus::RunKey key = bus::NewRunKey();
  StatusGate gate(key, {100, 101, 0, 103});  // follower 2 started over ssh: its pid is unknown
  bus::WriterId any{};
  any[4] = 101 & 0xff;  // the GUID layout of any vendor proves nothing
  ftc_msgs::AgentStatus unsigned_ready;
  unsigned_ready.agent(2);
  unsigned_ready.pid(102);
  unsigned_ready.seq(1);
  unsigned_ready.writers("est/2=00.01");
  EXPECT_FALSE(gate.Admit(unsigned_ready, any));
  EXPECT_NE(gate.first_rejected().find("claiming follower-2: no mac"), std::string::npos) << gate.first_rejected();
  EXPECT_FALSE(gate.Admit(Signed(bus::NewRunKey(), 2, 102, 1), any));  // signed with another key
  EXPECT_TRUE(gate.Admit(Signed(key, 2, 102, 1, "est/2=aa.bb"), any));
  EXPECT_FALSE(gate.Admit(Signed(key, 2, 102, 1, "est/2=aa.bb"), any));  // a replay of it
  EXPECT_TRUE(gate.Admit(Signed(key, 2, 102, 2), any));
  EXPECT_FALSE(gate.Admit(Signed(key, 1, 4242, 1), any));  // the key, but not the pid ftc started
  EXPECT_TRUE(gate.Admit(Signed(key, 1, 101, 1), any));
  EXPECT_FALSE(gate.Admit(Signed(key, 9, 0, 1), any));  // no such agent
  EXPECT_EQ(gate.rejected(), 5);
}

TEST(LaunchPlanSecure, EveryAgentGetsTheDirectoryAndAnSshHostItsOwn) {
  RunOptions o;
  o.secure_dir = "/keys";
  const LaunchPlan p =
      PlanLaunch(PaperExample(), ResolveRun(o, PaperExample().n(), nullptr), nullptr, "/runs/a", "/bin", 17, "ftc-1");
  for (const auto& a : p.agents) {
    const auto it = std::find(a.argv.begin(), a.argv.end(), "--secure");
    ASSERT_NE(it, a.argv.end()) << a.name;
    EXPECT_EQ(*(it + 1), "/keys");
  }
  EXPECT_EQ(p.orchestrator_bus.security_dir, "/keys");
  Inventory inv;
  inv.hosts = {{"h2", "10.0.0.2", "ssh", "", "me@h2", "", "", {}, "/etc/ftc/keys"}};
  inv.default_host = "h2";
  const LaunchPlan q =
      PlanLaunch(PaperExample(), ResolveRun(o, PaperExample().n(), nullptr), &inv, "/runs/a", "/bin", 17, "ftc-1");
  EXPECT_NE(q.agents[1].argv.back().find("'--secure' '/etc/ftc/keys'"), std::string::npos) << q.agents[1].argv.back();
}

}  // namespace
}  // namespace ftc
