#include "ftc/scenario_yaml.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <utility>

#include <cmath>

namespace ftc {
namespace {

std::string ErrorsOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "test.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void ExpectSameScenario(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.protocol, b.protocol);
  ASSERT_EQ(a.graph.n, b.graph.n);
  ASSERT_EQ(a.graph.edges.size(), b.graph.edges.size());
  for (std::size_t e = 0; e < a.graph.edges.size(); ++e) {
    EXPECT_EQ(a.graph.edges[e].i, b.graph.edges[e].i);
    EXPECT_EQ(a.graph.edges[e].j, b.graph.edges[e].j);
    EXPECT_EQ(a.graph.edges[e].weight, b.graph.edges[e].weight);
  }
  EXPECT_EQ(a.graph.leader_links, b.graph.leader_links);
  ASSERT_EQ(a.followers.size(), b.followers.size());
  for (std::size_t i = 0; i < a.followers.size(); ++i) {
    EXPECT_EQ(a.followers[i].x0, b.followers[i].x0);
    EXPECT_EQ(a.followers[i].xhat0, b.followers[i].xhat0);
    EXPECT_EQ(a.followers[i].vhat0, b.followers[i].vhat0);
    EXPECT_EQ(a.followers[i].disturbance.phase, b.followers[i].disturbance.phase);
    EXPECT_EQ(a.followers[i].disturbance.omega, b.followers[i].disturbance.omega);
  }
  EXPECT_EQ(a.leader.input.kind, b.leader.input.kind);
  EXPECT_EQ(a.leader.input.amplitude, b.leader.input.amplitude);
  EXPECT_EQ(a.observer.deadline_velocity, b.observer.deadline_velocity);
  EXPECT_EQ(a.observer.deadline_position, b.observer.deadline_position);
  EXPECT_EQ(a.controller.rho2.alpha, b.controller.rho2.alpha);
  EXPECT_EQ(a.non_autonomous.alpha_hat[2], b.non_autonomous.alpha_hat[2]);
  EXPECT_EQ(a.simulation.dt, b.simulation.dt);
  EXPECT_EQ(a.simulation.duration, b.simulation.duration);
}

TEST(ScenarioYaml, EmbeddedDefaultIsThePaperExample) {
  const Scenario file = DefaultScenario();
  Scenario code = PaperExample();
  ExpectSameScenario(file, code);
  EXPECT_EQ(file.leader.u_max.value(), 4.0);
  EXPECT_EQ(file.followers[0].delta.value(), 1.0);
}

TEST(ScenarioYaml, FileOnDiskEqualsTheEmbeddedOne) {
  ExpectSameScenario(LoadScenarioFile(std::string(FTC_SCENARIO_DIR) + "/paper-example.yaml"), DefaultScenario());
}

TEST(ScenarioYaml, RoundTripIsExact) {
  Scenario s = DefaultScenario();
  s.followers[2].xhat0 = 0.1 + 0.2;  // not representable in few digits
  s.leader.input = Signal{};
  s.leader.input.kind = Signal::Kind::kPiecewise;
  s.leader.input.values = {1.0, -2.0 / 3.0, 0.5};
  s.leader.input.breaks = {0.5, 1.25};
  s.simulation.period = 1e-3;
  s.simulation.tolerance_tracking = 1e-2;
  const Scenario back = ParseScenario(ScenarioToYaml(s), "roundtrip");
  ExpectSameScenario(s, back);
  EXPECT_EQ(back.followers[2].xhat0, 0.1 + 0.2);
  EXPECT_EQ(back.leader.input.values, s.leader.input.values);
  EXPECT_EQ(back.leader.input.breaks, s.leader.input.breaks);
  EXPECT_EQ(back.simulation.period, s.simulation.period);
  EXPECT_EQ(back.simulation.tolerance_tracking, s.simulation.tolerance_tracking);
}

TEST(ScenarioYaml, UnknownKeyNamesKeyAndLine) {
  const std::string e = ErrorsOf("protocol: autonomous\nobserver:\n  alpah: 1.0\n");
  EXPECT_NE(e.find("test.yaml: observer.alpah: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("(line 3)"), std::string::npos) << e;
  EXPECT_NE(ErrorsOf("colour: red\n").find("colour: unknown key"), std::string::npos);
}

TEST(ScenarioYaml, WrongTypeNamesKeyAndLine) {
  const std::string e = ErrorsOf("simulation:\n  dt: fast\n");
  EXPECT_NE(e.find("simulation.dt: expected a number, got 'fast' (line 2)"), std::string::npos) << e;
  EXPECT_NE(ErrorsOf("observer: 3\n").find("observer: expected a mapping"), std::string::npos);
  EXPECT_NE(
      ErrorsOf("non_autonomous:\n  alpha_hat: [1, 2]\n").find("non_autonomous.alpha_hat: expected a list of three"),
      std::string::npos);
}

// A signal's defining parameters have no default (a forgotten one was once a silent 0).
TEST(ScenarioYaml, SignalWithoutItsParametersIsAnErrorNamingTheKey) {
  const std::string c = ErrorsOf("leader:\n  input: {type: constant}\n");
  EXPECT_NE(c.find("leader.input.value: missing: a constant signal needs its value (line 2)"), std::string::npos) << c;
  const std::string cos = ErrorsOf("leader:\n  input: {type: cosine}\n");
  EXPECT_NE(cos.find("leader.input.amplitude: missing"), std::string::npos) << cos;
  EXPECT_NE(cos.find("leader.input.omega: missing"), std::string::npos) << cos;
  EXPECT_EQ(ErrorsOf("leader:\n  input: {type: sine, amplitude: 1, omega: 2}\n"), "");  // phase, offset: 0
}

// The name becomes part of an output directory: nothing that leaves it or hides it.
TEST(ScenarioYaml, NameMustBeAPlainFileName) {
  for (const char* bad : {"x/../../../escaped", "..", ".hidden", "a b", "tab\\there", "\"\""}) {
    const std::string e =
        ErrorsOf(std::string("name: ") + (bad[0] == '"' ? "\"\"" : std::string("\"") + bad + "\"") + "\n");
    EXPECT_NE(e.find("name: "), std::string::npos) << bad;
    EXPECT_FALSE(e.empty()) << bad;
  }
  EXPECT_NE(ErrorsOf("name: \"x/../y\"\n").find("name: may hold letters, digits, '.', '_' and '-' only (found '/')"),
            std::string::npos);
  EXPECT_NE(ErrorsOf("name: " + std::string(101, 'a') + "\n").find("must be 1 to 100 characters (got 101)"),
            std::string::npos);
  EXPECT_EQ(ErrorsOf("name: my-run_2.v1\n"), "");
}

// non_autonomous.design (docs/paper-notes.md, "Theorem 5, corrected"): corrected by default,
// its T_alpha and T_beta the smallest whose windows cover the deadlines in tau-time; a given T
// that does not is an error naming the minimum; paper takes the paper's values.
TEST(ScenarioYaml, NonAutonomousDesignIsCorrectedByDefault) {
  const Scenario c = ParseScenario("protocol: non-autonomous\n", "t.yaml");
  EXPECT_EQ(c.non_autonomous.design, NonAutonomousDesign::kCorrected);
  EXPECT_NEAR(c.non_autonomous.horizon[0], 0.1031507, 1e-6);
  EXPECT_NEAR(c.non_autonomous.horizon[1], 0.9077016, 1e-6);
  EXPECT_EQ(c.non_autonomous.horizon[2], 1.5);
  const Scenario p = ParseScenario("non_autonomous:\n  design: paper\n  T: [0.016, 0.055, 1.5]\n", "t.yaml");
  EXPECT_EQ(p.non_autonomous.design, NonAutonomousDesign::kPaper);
  EXPECT_EQ(p.non_autonomous.horizon[0], 0.016);
  const std::string e = ErrorsOf("non_autonomous:\n  T: [0.016, 0.055, 1.5]\n");
  EXPECT_NE(e.find("non_autonomous.T: T_alpha = 0.016 s is too short for design: corrected"), std::string::npos) << e;
  EXPECT_NE(e.find("give at least 0.103151 s, or design: paper"), std::string::npos) << e;
  EXPECT_NE(e.find("T_beta = 0.055 s"), std::string::npos) << e;
  EXPECT_NE(ErrorsOf("non_autonomous:\n  design: optimal\n").find("must be corrected or paper, got 'optimal'"),
            std::string::npos);
  const Scenario back = ParseScenario(ScenarioToYaml(c), "roundtrip");
  EXPECT_EQ(back.non_autonomous.design, NonAutonomousDesign::kCorrected);
  EXPECT_EQ(back.non_autonomous.horizon[0], c.non_autonomous.horizon[0]);
}

TEST(ScenarioYaml, NaNAndInfinityAreRejected) {
  EXPECT_NE(ErrorsOf("leader:\n  x: .nan\n").find("leader.x: must be a finite number, got '.nan' (line 2)"),
            std::string::npos);
  EXPECT_NE(ErrorsOf("simulation:\n  duration: .inf\n").find("simulation.duration: must be a finite number"),
            std::string::npos);
}

TEST(ScenarioYaml, OutOfRangeValuesNameFieldAndLine) {
  const std::string e = ErrorsOf("simulation:\n  dt: -1.0e-5\n");
  EXPECT_NE(e.find("simulation.dt: must be a finite number > 0 (got -1e-05) (line 2)"), std::string::npos) << e;
  EXPECT_NE(ErrorsOf("observer:\n  k: 0\n").find("observer.k: must be a finite number > 0"), std::string::npos);
  EXPECT_NE(ErrorsOf("simulation:\n  dt: 1.0e-5\n  period: 1.5e-5\n").find("whole multiple of simulation.dt"),
            std::string::npos);
  EXPECT_NE(ErrorsOf("controller:\n  T1: 0\n").find("controller.T1"), std::string::npos);
}

TEST(ScenarioYaml, BadGraphsAreRejectedWithTheEdge) {
  const std::string base =
      "followers:\n  - {x: 0, v: 0, xhat: 0, vhat: 0}\n  - {x: 1, v: 0, xhat: 0, vhat: 0}\n  - {x: 2, v: 0, xhat: 0, "
      "vhat: 0}\n";
  std::string e = ErrorsOf(base + "graph:\n  edges: [[1, 2], [2, 2]]\n  leader_links: {1: 1}\n");
  EXPECT_NE(e.find("edge 2 (2-2): self-loop"), std::string::npos) << e;
  EXPECT_NE(e.find("follower 3 is not reachable from the leader"), std::string::npos) << e;
  e = ErrorsOf(base + "graph:\n  edges: [[1, 2], [2, 3]]\n  leader_links: {4: 1}\n");
  EXPECT_NE(e.find("graph.leader_links.4: follower index out of range 1..3"), std::string::npos) << e;
  e = ErrorsOf(base + "graph:\n  edges: [[1, 2, -2], [2, 3]]\n  leader_links: {1: 1}\n");
  EXPECT_NE(e.find("weight must be finite and > 0"), std::string::npos) << e;
  e = ErrorsOf(base + "graph:\n  edges: [[1, 2.5]]\n  leader_links: {1: 1}\n");
  EXPECT_NE(e.find("graph.edges[1][2]: expected a whole number"), std::string::npos) << e;
  e = ErrorsOf(base);
  EXPECT_NE(e.find("must give both"), std::string::npos) << e;
}

TEST(ScenarioYaml, DirectedGraphsAreReadCheckedAndWrittenBack) {
  const std::string base = "followers:\n  - {x: 0, v: 0, xhat: 0, vhat: 0}\n  - {x: 1, v: 0, xhat: 0, vhat: 0}\n";
  // [1, 2]: 1 hears 2; the leader reaches 2, so both are reached.
  const Scenario s = ParseScenario(base + "graph:\n  directed: true\n  edges: [[1, 2]]\n  leader_links: {2: 1}\n", "d");
  EXPECT_TRUE(s.graph.directed);
  EXPECT_TRUE(ParseScenario(ScenarioToYaml(s), "roundtrip").graph.directed);
  EXPECT_FALSE(ParseScenario(ScenarioToYaml(DefaultScenario()), "roundtrip").graph.directed);
  // The other way round, 1 is out of the leader's reach: named, with the direction explained.
  std::string e = ErrorsOf(base + "graph:\n  directed: true\n  edges: [[2, 1]]\n  leader_links: {2: 1}\n");
  EXPECT_NE(e.find("follower 1 is not reachable from the leader (no directed path"), std::string::npos) << e;
  e = ErrorsOf(base + "graph:\n  directed: maybe\n  edges: [[1, 2]]\n  leader_links: {2: 1}\n");
  EXPECT_NE(e.find("graph.directed: expected true or false, got 'maybe' (line 5)"), std::string::npos) << e;
}

TEST(ScenarioYaml, ASwitchingScheduleIsReadCheckedAndWrittenBack) {
  const std::string base =
      "followers:\n  - {x: 0, v: 0, xhat: 0, vhat: 0}\n  - {x: 1, v: 0, xhat: 0, vhat: 0}\n"
      "graph:\n  edges: [[1, 2]]\n  leader_links: {1: 1}\n  schedule:\n";
  const Scenario s = ParseScenario(base +
                                       "    - {from: 0.5, edges: [[1, 2, 3.0]], leader_links: {2: 1}}\n"
                                       "    - {from: 1.0, edges: [], leader_links: {1: 1, 2: 2}}\n",
                                   "s");
  ASSERT_EQ(s.graph.schedule.size(), 2U);
  EXPECT_EQ(s.graph.schedule[0].from, 0.5);
  EXPECT_EQ(s.graph.schedule[0].edges[0].weight, 3.0);
  EXPECT_EQ(s.graph.schedule[1].leader_links, (std::vector<double>{1.0, 2.0}));
  const Scenario back = ParseScenario(ScenarioToYaml(s), "roundtrip");
  ASSERT_EQ(back.graph.schedule.size(), 2U);
  EXPECT_EQ(back.graph.schedule[1].from, 1.0);
  EXPECT_EQ(back.graph.schedule[0].leader_links, s.graph.schedule[0].leader_links);
  EXPECT_TRUE(back.graph.schedule[1].edges.empty());
  // Every phase is checked like the first graph, its errors named under the entry, with lines.
  const std::string e = ErrorsOf(base +
                                 "    - {from: 0.5, edges: [[1, 2]], leader_links: {2: 1}, colour: red}\n"
                                 "    - {from: 0.4, edges: [[1, 1]], leader_links: {2: 1}}\n"
                                 "    - {edges: [], leader_links: {2: 1}}\n");
  EXPECT_NE(e.find("graph.schedule[1].colour: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("graph.schedule[2].from: must be finite and after the previous entry's from (got 0.4) (line 9)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("graph.schedule[2].edges[1]: edge 1 (1-1): self-loop on follower 1 (line 9)"), std::string::npos)
      << e;
  EXPECT_NE(e.find("graph.schedule[3].from: missing (required)"), std::string::npos) << e;
  EXPECT_NE(e.find("graph.schedule[3].edges: follower 1 is not reachable from the leader"), std::string::npos) << e;
}

TEST(ScenarioYaml, FormationOffsetsAreReadCheckedAndWrittenBack) {
  const std::string graph = "graph:\n  edges: [[1, 2]]\n  leader_links: {1: 1}\n";
  const Scenario s = ParseScenario(
      "followers:\n  - {x: 0, v: 0, xhat: 0, vhat: 0, offset: -1.5}\n  - {x: 1, v: 0, xhat: 0, vhat: 0}\n" + graph,
      "f");
  EXPECT_EQ(s.followers[0].offset, -1.5);
  EXPECT_EQ(s.followers[1].offset, 0.0);  // no offset: no formation for that follower
  EXPECT_EQ(FormationOffsets(s), (std::vector<double>{-1.5, 0.0}));
  EXPECT_TRUE(FormationOffsets(DefaultScenario()).empty());
  EXPECT_EQ(ParseScenario(ScenarioToYaml(s), "roundtrip").followers[0].offset, -1.5);
  const std::string e = ErrorsOf(
      "followers:\n  - {x: 0, v: 0, xhat: 0, vhat: 0, offset: left}\n  - {x: 1, v: 0, xhat: 0, vhat: 0, offset: "
      ".nan}\n" +
      graph);
  EXPECT_NE(e.find("followers[1].offset: expected a number, got 'left' (line 2)"), std::string::npos) << e;
  EXPECT_NE(e.find("followers[2].offset"), std::string::npos) << e;
}

TEST(ScenarioYaml, AgentsInThePlaneAreReadCheckedAndWrittenBack) {
  const std::string graph = "graph:\n  edges: [[1, 2]]\n  leader_links: {1: 1}\n";
  const std::string leader =
      "dimension: 2\nleader:\n  x: [1.0, -2.0]\n  v: [0.5, 0.0]\n  input: [{type: sine, amplitude: 1.0, omega: 2.0}, "
      "0.25]\n"
      "  u_max: 1.0\n";
  const Scenario s =
      ParseScenario(leader +
                        "followers:\n  - {x: [0, 1], v: [0, 0], xhat: [0, 0], vhat: [0, 0], delta: [0.1, 0.2],"
                        " offset: [1.5, -1.5], disturbance: [0.1, -0.2]}\n"
                        "  - {x: [3, 4], v: [0, 0], xhat: [0, 0], vhat: [0, 0]}\n" +
                        graph,
                    "plane");
  ASSERT_EQ(s.dimension(), 2);
  const Scenario y = AxisScenario(s, 1);
  EXPECT_EQ(s.leader.x0, 1.0);
  EXPECT_EQ(y.leader.x0, -2.0);
  EXPECT_EQ(y.leader.input.kind, Signal::Kind::kConstant);
  EXPECT_EQ(y.leader.input.value, 0.25);
  EXPECT_EQ(y.leader.u_max.value(), 1.0);  // one bound for every axis
  EXPECT_EQ(s.followers[0].delta.value(), 0.1);
  EXPECT_EQ(y.followers[0].delta.value(), 0.2);
  EXPECT_EQ(y.followers[0].offset, -1.5);
  EXPECT_EQ(y.followers[0].disturbance.value, -0.2);
  EXPECT_EQ(y.followers[1].x0, 4.0);
  const Scenario back = ParseScenario(ScenarioToYaml(s), "roundtrip");
  ASSERT_EQ(back.dimension(), 2);
  EXPECT_EQ(AxisScenario(back, 1).followers[1].x0, 4.0);
  EXPECT_EQ(AxisScenario(back, 1).followers[0].offset, -1.5);
  EXPECT_EQ(AxisScenario(back, 1).leader.input.value, 0.25);
  // Every shape error in one pass, each with its key, its axis and its line.
  const std::string e = ErrorsOf(
      "dimension: 2\nleader:\n  x: [1.0]\n  v: 3.0\n  input: {type: sine}\n"
      "followers:\n  - {x: [0, 1], v: [0, 0], xhat: [0, bad], vhat: [0, 0]}\n"
      "  - {x: [3, 4], v: [0, 0], vhat: [0, 0]}\n" +
      graph);
  EXPECT_NE(e.find("leader.x: expected a list of 2 values, one per axis (dimension: 2), got 1 (line 3)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("leader.v: expected a list of 2 values, one per axis (dimension: 2) (line 4)"), std::string::npos)
      << e;
  EXPECT_NE(e.find("leader.input: expected a list of 2 values"), std::string::npos) << e;
  EXPECT_NE(e.find("followers[1].xhat[2]: expected a number, got 'bad' (line 7)"), std::string::npos) << e;
  EXPECT_NE(e.find("followers[2].xhat: missing (required)"), std::string::npos) << e;
  EXPECT_NE(ErrorsOf("dimension: 4\n").find("dimension: expected 1, 2 or 3"), std::string::npos);
  EXPECT_NE(ErrorsOf("dimension: 2\n").find("leader: missing (required where dimension > 1)"), std::string::npos);
}

TEST(ScenarioYaml, SignalsAreParsedAndChecked) {
  const Scenario s = ParseScenario(
      "leader:\n  input: {type: piecewise, segments: [{value: 1, until: 0.5}, {value: -1}]}\n  u_max: 1\n", "t");
  EXPECT_EQ(Evaluate(s.leader.input, 0.2), 1.0);
  EXPECT_EQ(Evaluate(s.leader.input, 0.7), -1.0);
  EXPECT_NE(ErrorsOf("leader:\n  input: {type: square}\n").find("unknown signal type 'square'"), std::string::npos);
  EXPECT_NE(ErrorsOf("leader:\n  input: {type: piecewise, segments: [{value: 1}, {value: 2}]}\n").find("needs one"),
            std::string::npos);
  EXPECT_NE(
      ErrorsOf(
          "leader:\n  input: {type: piecewise, segments: [{value: 1, until: 2}, {value: 2, until: 1}, {value: 0}]}\n")
          .find("must increase"),
      std::string::npos);
  const Scenario c = ParseScenario("leader:\n  input: 2.5\n", "t");
  EXPECT_EQ(Evaluate(c.leader.input, 10.0), 2.5);
}

TEST(ScenarioYaml, MalformedYamlIsAnError) {
  EXPECT_NE(ErrorsOf("observer: [1, 2\n").find("not valid YAML"), std::string::npos);
}

// Every error of a file in one pass, each with the line of the item it is about: a bad leader
// link no longer hides the edge errors (self-loop, index out of range, negative weight,
// duplicate, unreachable follower), and each edge error names the edge's own line.
TEST(ScenarioYaml, EveryErrorInOnePassWithItsOwnLine) {
  const std::string text =
      "followers:\n"                          // line 1
      "  - {x: 0, v: 0, xhat: 0, vhat: 0}\n"  // 2
      "  - {x: 1, v: 0, xhat: 0, vhat: 0}\n"  // 3
      "  - {x: 2, v: 0, xhat: 0, vhat: 0}\n"  // 4
      "  - {x: 3, v: 0, xhat: 0, vhat: 0}\n"  // 5
      "  - {x: 4, v: 0, xhat: 0, vhat: 0}\n"  // 6
      "graph:\n"                              // 7
      "  edges:\n"                            // 8
      "    - [1, 2]\n"                        // 9
      "    - [2, 2]\n"                        // 10: self-loop
      "    - [1, 9]\n"                        // 11: out of range
      "    - [2, 3, -1]\n"                    // 12: negative weight
      "    - [2, 1]\n"                        // 13: duplicate
      "  leader_links: {1: 1, 7: 1}\n"        // 14: 7 out of range; 4, 5 unreachable
      "simulation:\n"                         // 15
      "  dt: -1\n";                           // 16
  const std::string e = ErrorsOf(text);
  EXPECT_NE(e.find("graph.leader_links.7: follower index out of range 1..5 (line 14)"), std::string::npos) << e;
  EXPECT_NE(e.find("edge 2 (2-2): self-loop on follower 2 (line 10)"), std::string::npos) << e;
  EXPECT_NE(e.find("edge 3 (1-9): follower index out of range 1..5 (line 11)"), std::string::npos) << e;
  EXPECT_NE(e.find("edge 4 (2-3): weight must be finite and > 0 (got -1) (line 12)"), std::string::npos) << e;
  EXPECT_NE(e.find("edge 5 (2-1): duplicate edge"), std::string::npos) << e;
  EXPECT_NE(e.find("(line 13)"), std::string::npos) << e;
  EXPECT_NE(e.find("follower 3 is not reachable"), std::string::npos) << e;
  EXPECT_NE(e.find("follower 4 is not reachable"), std::string::npos) << e;
  EXPECT_NE(e.find("simulation.dt: must be a finite number > 0 (got -1) (line 16)"), std::string::npos) << e;
}

TEST(ScenarioYaml, AFollowerWithoutItsStateIsAnError) {
  const std::string e = ErrorsOf(
      "followers:\n  - {x: 0, v: 0, xhat: 0, vhat: 0}\n  - {x: 1, xhat: 0}\ngraph:\n  edges: [[1, 2]]\n  leader_links: "
      "{1: 1}\n");
  EXPECT_NE(e.find("followers[2].v: missing (required) (line 3)"), std::string::npos) << e;
  EXPECT_NE(e.find("followers[2].vhat: missing (required) (line 3)"), std::string::npos) << e;
  EXPECT_EQ(e.find("followers[1]"), std::string::npos) << e;
  EXPECT_EQ(e.find("followers[2].x:"), std::string::npos) << e;
}

// The limit on N is checked from the list's length, before any follower is built: a list far
// over it fails at once with the limit in the message.
TEST(ScenarioYaml, TooManyFollowersIsAnErrorBeforeAnythingIsBuilt) {
  std::string text = "followers:\n";
  for (int i = 0; i < kMaxFollowers + 1; ++i) text += "  - {x: 0, v: 0, xhat: 0, vhat: 0}\n";
  text += "graph:\n  edges: []\n  leader_links: {1: 1}\n";
  const std::string e = ErrorsOf(text);
  EXPECT_NE(e.find("followers: 1001 followers: at most 1000 are supported (line 2)"), std::string::npos) << e;
  EXPECT_EQ(e.find("not reachable"), std::string::npos) << e;  // no graph checks of a list not read
}

TEST(ScenarioYaml, AnEmptyScenarioIsAnError) {
  EXPECT_NE(ErrorsOf("").find("the scenario is empty"), std::string::npos);
  EXPECT_NE(ErrorsOf("# only a comment\n").find("the scenario is empty"), std::string::npos);
}

TEST(ScenarioYaml, DirectoriesAndNonFilesAreErrors) {
  const auto dir = std::filesystem::temp_directory_path();
  for (const auto& [path, what] :
       {std::pair<std::string, std::string>{dir.string(), "is a directory"}, {"/dev/null", "is not a regular file"}}) {
    try {
      LoadScenarioFile(path);
      FAIL() << path;
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": " + what), std::string::npos) << e.what();
    }
  }
}

TEST(ScenarioYaml, MissingFileIsAnError) {
  try {
    LoadScenarioFile("/nonexistent/file.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/file.yaml: cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace ftc
