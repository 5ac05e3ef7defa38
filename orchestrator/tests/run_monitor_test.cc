// The supervisor's decisions with synthetic times: when it starts a run, and when and why it
// ends one. Each expected message is the one a user reads in summary.json's partial_reason.
#include "ftc/run_monitor.h"

#include <gtest/gtest.h>

#include "ftc/scenario.h"

namespace ftc {
namespace {

using Clock = RunMonitor::Clock;
using bus::AgentState;
constexpr int kN = 2;  // leader, follower-1, follower-2, plant

Clock::time_point At(double s) {
  return Clock::time_point{} + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

void ReportAll(RunMonitor& m, AgentState st, long long step, double t) {
  for (int a = 0; a <= kN + 1; ++a) m.OnStatus({a, st, step, 100 + a, "", 0.0, 0, "", ""}, At(t));
}

/// Every process READY at 0.1 s, all matched: the monitor says START at 0.2 s.
::testing::AssertionResult Started(RunMonitor& m) {
  ReportAll(m, AgentState::kReady, -1, 0.1);
  if (m.Tick(At(0.2), true) == RunMonitor::Action::kStart) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "no START with every process ready and matched";
}

TEST(RunMonitor, StartsOnlyWhenEveryProcessIsReadyAndMatched) {
  RunMonitor m(kN, 10, 30.0, 5.0, At(0));
  EXPECT_EQ(m.Tick(At(0.1), true), RunMonitor::Action::kWait);
  for (int a = 0; a <= kN; ++a) m.OnStatus({a, AgentState::kReady, -1, 100 + a, "", 0.0, 0, "", ""}, At(0.2));
  EXPECT_EQ(m.Tick(At(0.3), true), RunMonitor::Action::kWait);  // the plant is not ready yet
  m.OnStatus({kN + 1, AgentState::kReady, -1, 103, "", 0.0, 0, "", ""}, At(0.4));
  EXPECT_EQ(m.Tick(At(0.5), false), RunMonitor::Action::kWait);  // the orchestrator's own readers not matched
  EXPECT_EQ(m.Tick(At(0.6), true), RunMonitor::Action::kStart);
  EXPECT_DOUBLE_EQ(m.discovery_seconds(), 0.6);
  EXPECT_EQ(m.phase(), RunMonitor::Phase::kRunning);
  EXPECT_EQ(m.Tick(At(0.7), true), RunMonitor::Action::kWait);  // START is sent once
}

TEST(RunMonitor, EndsCompleteWhenEveryProcessIsDone) {
  RunMonitor m(kN, 10, 30.0, 5.0, At(0));
  ASSERT_TRUE(Started(m));
  ReportAll(m, AgentState::kRunning, 5, 0.3);
  EXPECT_EQ(m.min_step(), 5);
  EXPECT_EQ(m.Tick(At(0.4), true), RunMonitor::Action::kWait);
  ReportAll(m, AgentState::kDone, 10, 0.5);
  // A process that exits after DONE is no failure.
  m.OnExit(1, 101, "exited with code 0");
  EXPECT_EQ(m.Tick(At(0.6), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure(), "");
}

TEST(RunMonitor, DiscoveryTimeoutNamesWhoIsMissingAndWhy) {
  RunMonitor m(kN, 10, 10.0, 5.0, At(0));
  m.OnStatus({0, AgentState::kReady, -1, 100, "", 0.0, 0, "", ""}, At(1));
  m.OnStatus({1, AgentState::kStarting, -1, 101, "waiting for ftc/est/2 (0/1)", 0.0, 0, "", ""}, At(1));
  EXPECT_EQ(m.Tick(At(14.9), true), RunMonitor::Action::kWait);  // the agents' own 10 s, plus 5 s for their word
  EXPECT_EQ(m.Tick(At(15.1), true), RunMonitor::Action::kEnd);
  EXPECT_NE(m.failure().find("discovery did not complete within 10 s"), std::string::npos) << m.failure();
  EXPECT_NE(m.failure().find("follower-1 [waiting for ftc/est/2 (0/1)]"), std::string::npos) << m.failure();
  EXPECT_NE(m.failure().find("plant [no status received]"), std::string::npos) << m.failure();
  EXPECT_EQ(m.failure().find("leader ["), std::string::npos) << m.failure();
}

TEST(RunMonitor, AProcessThatDiesNamesItselfWithItsLastPeriod) {
  RunMonitor m(kN, 100, 30.0, 5.0, At(0));
  ASSERT_TRUE(Started(m));
  m.OnStatus({2, AgentState::kRunning, 41, 102, "", 0.0, 0, "", ""}, At(0.3));
  m.OnExit(2, 102, "killed by signal 9");
  m.OnExit(1, 101, "exited with code 4");  // a consequence: the first cause is kept
  EXPECT_EQ(m.Tick(At(0.4), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure(), "follower-2 (pid 102) killed by signal 9 after reporting period 41; see logs/follower-2.log");
}

// An agent host's exit is each of its agents': the first not done names itself and its host,
// whose log it wrote.
TEST(RunMonitor, AHostThatDiesNamesItsAgentAndItsLog) {
  RunMonitor m(kN, 100, 30.0, 5.0, At(0));
  ASSERT_TRUE(Started(m));
  m.OnStatus({1, AgentState::kDone, 100, 101, "", 0.0, 0, "", ""}, At(0.3));
  m.OnExit(1, 101, "killed by signal 9", "agents-1-2");  // done before: no failure
  m.OnExit(2, 101, "killed by signal 9", "agents-1-2");
  EXPECT_EQ(m.Tick(At(0.4), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure(),
            "follower-2 (pid 101, in agents-1-2) killed by signal 9 after reporting period -1; see "
            "logs/agents-1-2.log");
}

TEST(RunMonitor, AFailedStatusEndsTheRunWithItsMessage) {
  RunMonitor m(kN, 100, 30.0, 5.0, At(0));
  ASSERT_TRUE(Started(m));
  m.OnStatus({1, AgentState::kFailed, 7, 101, "rejected input: ftc/est/2: non-finite xhat", 0.0, 0, "", ""}, At(0.3));
  EXPECT_EQ(m.Tick(At(0.4), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure(), "follower-1 failed: rejected input: ftc/est/2: non-finite xhat");
}

TEST(RunMonitor, NoProgressForTheStallTimeoutNamesTheSilentProcess) {
  RunMonitor m(kN, 100, 30.0, 3.0, At(0));
  ASSERT_TRUE(Started(m));
  ReportAll(m, AgentState::kRunning, 20, 1.0);
  // Everyone but follower-2 keeps saying what it waits for, without progress.
  for (double t = 1.5; t < 4.0; t += 0.5) {
    for (int a : {0, 1, 3})
      m.OnStatus({a, AgentState::kRunning, 20, 100 + a, "waiting for follower 2", 0.0, 0, "", ""}, At(t));
    EXPECT_EQ(m.Tick(At(t), true), RunMonitor::Action::kWait) << t;
  }
  EXPECT_EQ(m.Tick(At(4.1), true), RunMonitor::Action::kEnd);
  EXPECT_NE(m.failure().find("follower-2 (pid 102) has sent no status for 3.1 s (stall timeout 3 s) after period 20"),
            std::string::npos)
      << m.failure();
  EXPECT_NE(m.failure().find("hung or frozen; leader: waiting for follower 2"), std::string::npos) << m.failure();
}

// Real time: the others go on (their periods advance) while the plant is frozen; the plant is
// named once it has been silent for the stall timeout, not when the run ends.
TEST(RunMonitor, ASilentProcessIsNamedWhileTheOthersGoOn) {
  RunMonitor m(kN, 100000, 30.0, 2.0, At(0));
  ASSERT_TRUE(Started(m));
  long long k = 0;
  for (double t = 0.25; t < 2.3; t += 0.25) {
    for (int a : {0, 1, 2}) m.OnStatus({a, AgentState::kRunning, k, 100 + a, "", 0.0, 0, "", ""}, At(t));
    if (t < 0.3) m.OnStatus({3, AgentState::kRunning, k, 103, "", 0.0, 0, "", ""}, At(t));  // then frozen
    k += 250;
    EXPECT_EQ(m.Tick(At(t), true), RunMonitor::Action::kWait) << t;
  }
  EXPECT_EQ(m.Tick(At(2.3), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure(),
            "plant (pid 103) has sent no status for 2.1 s (stall timeout 2 s) after period 0: it is hung or frozen");
}

// Real time at 1 kHz: the liveness window is 0.5 s (50 periods are 0.05 s; a running process
// reports every 0.1 s). A plant last heard at t = 0.3 s that the kernel shows stopped is named
// frozen at 0.85 s, not after the 20 s stall timeout; one that still runs (an overloaded
// machine starves it) is not named before the stall timeout.
TEST(RunMonitor, RealTimeNamesAStoppedProcessFrozenWithinItsLivenessWindow) {
  EXPECT_DOUBLE_EQ(LivenessWindow(1000.0, 20.0), 0.5);
  EXPECT_DOUBLE_EQ(LivenessWindow(50.0, 20.0), 1.0);   // 50 periods of 20 ms
  EXPECT_DOUBLE_EQ(LivenessWindow(1000.0, 0.2), 0.2);  // never above --stall-timeout
  for (const char state : {'T', 'R'}) {
    RunMonitor m(kN, 100000, 30.0, 20.0, At(0));
    m.SetLivenessWindow(LivenessWindow(1000.0, 20.0), [state](int a) { return a == 3 ? state : 'S'; });
    ASSERT_TRUE(Started(m));
    long long k = 0;
    for (double t = 0.1; t < 0.8; t += 0.1) {
      for (int a : {0, 1, 2}) m.OnStatus({a, AgentState::kRunning, k, 100 + a, "", 0.0, 0, "", ""}, At(t));
      if (t < 0.35) m.OnStatus({3, AgentState::kRunning, k, 103, "", 0.0, 0, "", ""}, At(t));  // then silent
      k += 100;
      EXPECT_EQ(m.Tick(At(t), true), RunMonitor::Action::kWait) << t;
    }
    if (state == 'T') {
      EXPECT_EQ(m.Tick(At(0.85), true), RunMonitor::Action::kEnd);
      EXPECT_EQ(m.failure(),
                "plant (pid 103) is frozen: stopped (SIGSTOP), no status for 0.6 s (liveness window 0.5 s) after "
                "period 200");
    } else {
      EXPECT_EQ(m.Tick(At(0.85), true), RunMonitor::Action::kWait);  // running, only late: not frozen
      EXPECT_EQ(m.failure(), "");
    }
  }
}

// Everyone keeps reporting, nobody progresses (a sample lost for good, say): named as a stall,
// with what each one waits for.
TEST(RunMonitor, NoProgressWhileEveryoneReportsIsAStall) {
  RunMonitor m(kN, 100, 30.0, 2.0, At(0));
  ASSERT_TRUE(Started(m));
  ReportAll(m, AgentState::kRunning, 7, 0.3);
  for (double t = 0.5; t < 2.4; t += 0.5) {
    for (int a = 0; a <= kN + 1; ++a)
      m.OnStatus({a, AgentState::kRunning, 7, 100 + a, "waiting for period 8", 0.0, 0, "", ""}, At(t));
    EXPECT_EQ(m.Tick(At(t), true), RunMonitor::Action::kWait) << t;
  }
  for (int a = 0; a <= kN + 1; ++a)
    m.OnStatus({a, AgentState::kRunning, 7, 100 + a, "waiting for period 8", 0.0, 0, "", ""}, At(2.4));
  EXPECT_EQ(m.Tick(At(2.4), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure().rfind("no progress for 2 s: ", 0), 0u) << m.failure();
  EXPECT_NE(m.failure().find("follower-1: waiting for period 8"), std::string::npos) << m.failure();
}

// A process that is done lingers for STOP without reporting: that is not silence.
TEST(RunMonitor, AProcessThatIsDoneMayBeSilent) {
  RunMonitor m(kN, 100, 30.0, 2.0, At(0));
  ASSERT_TRUE(Started(m));
  m.OnStatus({0, AgentState::kDone, 100, 100, "", 0.0, 0, "", ""}, At(0.3));
  for (double t = 0.5; t < 3.0; t += 0.5)
    for (int a : {1, 2, 3}) m.OnStatus({a, AgentState::kRunning, 99, 100 + a, "waiting", 0.0, 0, "", ""}, At(t));
  for (int a : {1, 2, 3}) m.OnStatus({a, AgentState::kRunning, 100, 100 + a, "", 0.0, 0, "", ""}, At(3.0));
  EXPECT_EQ(m.Tick(At(3.0), true), RunMonitor::Action::kWait);
  EXPECT_EQ(m.failure(), "");
}

TEST(RunMonitor, InterruptEndsTheRun) {
  RunMonitor m(kN, 100, 30.0, 3.0, At(0));
  m.OnInterrupt();
  EXPECT_EQ(m.Tick(At(0.1), false), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure(), "interrupted (SIGINT/SIGTERM)");
}

TEST(RunMonitor, ReportsOfUnknownAgentsAreIgnored) {
  RunMonitor m(kN, 100, 30.0, 3.0, At(0));
  m.OnStatus({kN + 2, AgentState::kFailed, 1, 1, "intruder", 0.0, 0, "", ""}, At(0.1));
  m.OnStatus({-1, AgentState::kFailed, 1, 1, "intruder", 0.0, 0, "", ""}, At(0.1));
  EXPECT_EQ(m.Tick(At(0.2), false), RunMonitor::Action::kWait);
  EXPECT_EQ(m.failure(), "");
}

// --on-agent-loss continue, on the paper's graph (edges 1-3, 1-4, 1-5, 2-5; b1 = b2 = 1).
constexpr int kPaperN = 5;
void ReportPaper(RunMonitor& m, AgentState st, long long step, double t) {
  for (int a = 0; a <= kPaperN + 1; ++a) m.OnStatus({a, st, step, 100 + a, "", 0.0, 0, "", ""}, At(t));
}
RunMonitor PaperMonitorRunning() {
  RunMonitor m(kPaperN, 100, 30.0, 2.0, At(0));
  m.ContinueWithout({BuildGraphModel(PaperExample().graph)}, {});
  ReportPaper(m, AgentState::kReady, -1, 0.1);
  EXPECT_EQ(m.Tick(At(0.2), true), RunMonitor::Action::kStart);
  return m;
}

TEST(RunMonitorContinue, AFollowerThatDiesIsLostAndTheRunGoesOnToItsEnd) {
  RunMonitor m = PaperMonitorRunning();
  ReportPaper(m, AgentState::kRunning, 40, 0.3);
  m.OnExit(4, 104, "killed by signal 9");
  EXPECT_EQ(m.Tick(At(0.4), true), RunMonitor::Action::kWait);
  EXPECT_EQ(m.failure(), "");
  ASSERT_EQ(m.lost().size(), 1U);
  EXPECT_EQ(m.lost()[0].agent, 4);
  EXPECT_EQ(m.lost()[0].step, 40);
  EXPECT_EQ(m.lost()[0].reason,
            "follower-4 (pid 104) killed by signal 9 after reporting period 40; see logs/follower-4.log");
  // A lost follower does not hold the run's progress back, nor its end, nor come back.
  for (int a : {0, 1, 2, 3, 5, 6}) m.OnStatus({a, AgentState::kRunning, 90, 100 + a, "", 0.0, 0, "", ""}, At(1.0));
  EXPECT_EQ(m.min_step(), 90);
  m.OnStatus({4, AgentState::kRunning, 41, 104, "", 0.0, 0, "", ""}, At(1.1));
  EXPECT_EQ(m.min_step(), 90);
  for (int a : {0, 1, 2, 3, 5, 6}) m.OnStatus({a, AgentState::kRunning, 95, 100 + a, "", 0.0, 0, "", ""}, At(3.0));
  EXPECT_EQ(m.Tick(At(3.5), true), RunMonitor::Action::kWait);  // 4 silent since 1.1 s, but lost: no stall
  EXPECT_EQ(m.failure(), "");
  for (int a : {0, 1, 2, 3, 5, 6}) m.OnStatus({a, AgentState::kDone, 100, 100 + a, "", 0.0, 0, "", ""}, At(3.6));
  EXPECT_EQ(m.Tick(At(3.7), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure(), "");
}

TEST(RunMonitorContinue, AFrozenFollowerIsLostAfterTheStallTimeout) {
  RunMonitor m = PaperMonitorRunning();
  ReportPaper(m, AgentState::kRunning, 10, 0.3);
  for (int a : {0, 1, 2, 3, 5, 6}) m.OnStatus({a, AgentState::kRunning, 60, 100 + a, "", 0.0, 0, "", ""}, At(2.2));
  EXPECT_EQ(m.Tick(At(2.2), true), RunMonitor::Action::kWait);
  EXPECT_TRUE(m.lost().empty());  // 1.9 s of silence: within the 2 s stall timeout
  EXPECT_EQ(m.Tick(At(2.4), true), RunMonitor::Action::kWait);
  ASSERT_EQ(m.lost().size(), 1U);
  EXPECT_EQ(m.lost()[0].agent, 4);
  EXPECT_NE(m.lost()[0].reason.find("follower-4 (pid 104) has sent no status for 2.1 s"), std::string::npos)
      << m.lost()[0].reason;
  EXPECT_EQ(m.failure(), "");
}

TEST(RunMonitorContinue, LosingAFollowerOthersDependOnStopsTheRunAndSaysWho) {
  RunMonitor m = PaperMonitorRunning();
  ReportPaper(m, AgentState::kRunning, 40, 0.3);
  m.OnExit(1, 101, "killed by signal 9");
  EXPECT_EQ(m.Tick(At(0.4), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(m.failure(),
            "follower-1 (pid 101) killed by signal 9 after reporting period 40; see logs/follower-1.log; the run "
            "cannot go on without it (--on-agent-loss continue): follower-3, follower-4 would have no path to the "
            "leader");
}

TEST(RunMonitorContinue, LossesAccumulate) {
  RunMonitor m = PaperMonitorRunning();
  ReportPaper(m, AgentState::kRunning, 40, 0.3);
  m.OnStatus({4, AgentState::kFailed, 41, 104, "diverged", 0.0, 0, "", ""}, At(0.3));
  EXPECT_EQ(m.Tick(At(0.4), true), RunMonitor::Action::kWait);
  m.OnExit(5, 105, "killed by signal 9");  // without 4 and 5, follower 2 still hears the leader
  EXPECT_EQ(m.Tick(At(0.5), true), RunMonitor::Action::kWait);
  EXPECT_EQ(m.lost().size(), 2U);
  m.OnExit(2, 102, "killed by signal 9");  // 1 and 3 remain, 1 hears the leader
  EXPECT_EQ(m.Tick(At(0.6), true), RunMonitor::Action::kWait);
  m.OnExit(1, 101, "killed by signal 9");  // now 3 is alone
  EXPECT_EQ(m.Tick(At(0.7), true), RunMonitor::Action::kEnd);
  EXPECT_NE(m.failure().find("follower-3 would have no path to the leader"), std::string::npos) << m.failure();
}

TEST(RunMonitorContinue, TheLeaderAndThePlantAreNeverLost) {
  for (int agent : {0, kPaperN + 1}) {
    RunMonitor m = PaperMonitorRunning();
    ReportPaper(m, AgentState::kRunning, 40, 0.3);
    m.OnExit(agent, 100 + agent, "killed by signal 9");
    EXPECT_EQ(m.Tick(At(0.4), true), RunMonitor::Action::kEnd) << agent;
    EXPECT_TRUE(m.lost().empty());
  }
}

// A switching graph: only the phases still to come judge a loss. Phase 0 is the path
// 1-2-3-4-5 with the leader heard by 1, where losing 3 cuts 4 and 5 off; phase 1 (from period
// 50) is the paper's graph, where nobody is cut off without 3 (3 hears only 1, and 4 and 5
// hear 1 too).
TEST(RunMonitorContinue, ASwitchingGraphIsJudgedOnThePhasesStillToCome) {
  Graph path;
  path.n = kPaperN;
  path.edges = {{1, 2}, {2, 3}, {3, 4}, {4, 5}};
  path.leader_links = {1.0, 0.0, 0.0, 0.0, 0.0};
  const std::vector<GraphModel> phases = {BuildGraphModel(path), BuildGraphModel(PaperExample().graph)};
  const auto phase_at = [](long long k) -> std::size_t { return k >= 50 ? 1 : 0; };
  for (const long long at : {40LL, 60LL}) {
    RunMonitor m(kPaperN, 100, 30.0, 2.0, At(0));
    m.ContinueWithout(phases, phase_at);
    ReportPaper(m, AgentState::kReady, -1, 0.1);
    ASSERT_EQ(m.Tick(At(0.2), true), RunMonitor::Action::kStart);
    ReportPaper(m, AgentState::kRunning, at, 0.3);
    m.OnExit(3, 103, "killed by signal 9");
    m.Tick(At(0.4), true);
    if (at == 40) {  // the path is still in force: 4 and 5 would hear nobody
      EXPECT_NE(m.failure().find("follower-4, follower-5 would have no path to the leader"), std::string::npos)
          << m.failure();
      EXPECT_TRUE(m.lost().empty());
    } else {  // the path is over
      EXPECT_EQ(m.failure(), "");
      ASSERT_EQ(m.lost().size(), 1U);
      EXPECT_EQ(m.lost()[0].agent, 3);
    }
  }
}

TEST(RunMonitorContinue, BeforeTheStartEveryDeathEndsTheRun) {
  RunMonitor m(kPaperN, 100, 30.0, 2.0, At(0));
  m.ContinueWithout({BuildGraphModel(PaperExample().graph)}, {});
  m.OnExit(4, 104, "exited with code 1");
  EXPECT_EQ(m.Tick(At(0.1), true), RunMonitor::Action::kEnd);
  EXPECT_TRUE(m.lost().empty());
}

TEST(RunMonitorContinue, WithoutItAFollowerThatDiesEndsTheRun) {
  RunMonitor m(kPaperN, 100, 30.0, 2.0, At(0));  // --on-agent-loss stop, the default
  ReportPaper(m, AgentState::kReady, -1, 0.1);
  ASSERT_EQ(m.Tick(At(0.2), true), RunMonitor::Action::kStart);
  m.OnExit(4, 104, "killed by signal 9");
  EXPECT_EQ(m.Tick(At(0.3), true), RunMonitor::Action::kEnd);
  EXPECT_TRUE(m.lost().empty());
}

/// A topology with one agent of another build never starts: the failure names every such
/// agent, its host and its build, and what the orchestrator runs.
TEST(RunMonitor, RefusesAMixedVersionTopology) {
  const std::vector<std::string> hosts = {"alpha", "alpha", "beta", "gamma"};
  RunMonitor same(kN, 10, 30.0, 5.0, At(0));
  same.ExpectVersion("0.2.0 (git aaaa)", hosts);
  for (int a = 0; a <= kN + 1; ++a)
    same.OnStatus({a, AgentState::kReady, -1, 100 + a, "", 0.0, 0, "", "0.2.0 (git aaaa)"}, At(0.1));
  EXPECT_EQ(same.Tick(At(0.2), true), RunMonitor::Action::kStart);

  RunMonitor mixed(kN, 10, 30.0, 5.0, At(0));
  mixed.ExpectVersion("0.2.0 (git aaaa)", hosts);
  for (int a = 0; a <= kN + 1; ++a) {
    const std::string v = a == 2 ? "0.1.0 (git bbbb)" : (a == 3 ? "" : "0.2.0 (git aaaa)");
    mixed.OnStatus({a, AgentState::kReady, -1, 100 + a, "", 0.0, 0, "", v}, At(0.1));
  }
  EXPECT_EQ(mixed.Tick(At(0.2), true), RunMonitor::Action::kEnd);
  EXPECT_EQ(mixed.failure(),
            "mixed versions: this orchestrator is ftc 0.2.0 (git aaaa), but follower-2 on beta runs ftc 0.1.0 (git "
            "bbbb), plant on gamma runs a build that reports no version (install the same build on every host)");
}

}  // namespace
}  // namespace ftc
