// The collector merges record files written here (with the agents' own RecordWriter) into
// trajectory.csv, and says which file is missing or short; the report adds what a
// distributed run has to summary.json and names the worst real-time process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ftc/control_delay.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/run_collect.h"
#include "ftc/run_report.h"

namespace ftc {
namespace {

namespace fs = std::filesystem;

struct RunDir {
  RunDir()
      : path(fs::temp_directory_path() /
             ("ftc-collect-" + std::to_string(::getpid()) + "-" + std::to_string(++count))) {
    fs::create_directories(path / "records");
  }
  ~RunDir() { fs::remove_all(path); }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
  fs::path path;
  static inline int count = 0;
};

Scenario Small() {
  Scenario s = PaperExample();
  s.simulation.dt = 1e-3;
  s.simulation.duration = 0.004;  // periods 0..4
  s.simulation.sample_period = 1e-3;
  return s;
}

/// Writes records of periods 0..periods-1: leader (k, -k, 0.5), follower i (i + k/10, ...).
void WriteRecords(const RunDir& d, const Scenario& s, long long leader_periods, long long follower_periods) {
  RecordWriter l(d / "records/leader.bin", RecordKind::kLeader, 0, kLeaderFields, s.Steps() + 1);
  for (long long k = 0; k < leader_periods; ++k) {
    const double v[kLeaderFields] = {static_cast<double>(k), -static_cast<double>(k), 0.5};
    ASSERT_TRUE(l.Append(k, v));
  }
  for (int i = 1; i <= s.n(); ++i) {
    RecordWriter f(d / ("records/follower-" + std::to_string(i) + ".bin"), RecordKind::kFollower, i, kFollowerFields,
                   s.Steps() + 1);
    for (long long k = 0; k < (i == 3 ? follower_periods : leader_periods); ++k) {
      const double v[kFollowerFields] = {i + 0.1 * static_cast<double>(k), 1.0, 2.0, 3.0, 4.0};
      ASSERT_TRUE(f.Append(k, v));
    }
  }
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(CollectRecords, MergesEveryPeriodOfEveryAgent) {
  const Scenario s = Small();
  RunDir d;
  WriteRecords(d, s, 5, 5);
  MergeResult m;
  {
    TrajectoryWriter w(d / "trajectory.csv", s);
    m = CollectRecords(s, d.path.string(), Mode::kLockstep, w);
  }
  EXPECT_EQ(m.problem, "");
  EXPECT_EQ(m.periods, 5);
  const auto rows = Lines(d / "trajectory.csv");
  ASSERT_EQ(rows.size(), 6u);  // header + periods 0..4
  // Period 3: t = 0.003, x0 = 3, v0 = -3, then x1..x5 = i + 0.3.
  EXPECT_EQ(rows[4].rfind("0.0030000000000000001,3,-3,1.3,2.2999999999999998,3.2999999999999998,", 0), 0u) << rows[4];
}

TEST(CollectRecords, AShortRecordIsThePartialResultsProblem) {
  const Scenario s = Small();
  RunDir d;
  WriteRecords(d, s, 5, 2);  // follower 3 stopped after period 1
  TrajectoryWriter w(d / "trajectory.csv", s);
  const MergeResult m = CollectRecords(s, d.path.string(), Mode::kLockstep, w);
  w.Close();
  EXPECT_EQ(m.periods, 2);
  EXPECT_EQ(m.problem, "follower 3 recorded periods 0..1");
  EXPECT_EQ(Lines(d / "trajectory.csv").size(), 3u);
}

TEST(CollectRecords, AMissingFileIsNamed) {
  const Scenario s = Small();
  RunDir d;
  WriteRecords(d, s, 5, 5);
  fs::remove(d / "records/follower-2.bin");
  TrajectoryWriter w(d / "trajectory.csv", s);
  const MergeResult m = CollectRecords(s, d.path.string(), Mode::kLockstep, w);
  EXPECT_EQ(m.periods, 0);
  EXPECT_NE(m.problem.find("follower-2.bin"), std::string::npos) << m.problem;
}

TEST(CollectRecords, RealTimeNeedsThePlantsRecord) {
  const Scenario s = Small();
  RunDir d;
  WriteRecords(d, s, 5, 5);
  TrajectoryWriter w(d / "trajectory.csv", s);
  const MergeResult m = CollectRecords(s, d.path.string(), Mode::kRealtime, w);
  EXPECT_NE(m.problem.find("plant.bin"), std::string::npos) << m.problem;
}

nlohmann::json Loop(double overrun, double p99, const std::string& scheduling, long long overruns = 80) {
  return {{"deadline_overrun_ratio", overrun}, {"deadline_overruns", overruns},
          {"scheduling", scheduling},          {"jitter_us", {{"p50", 1.0}, {"p99", p99}, {"max", 2 * p99}}},
          {"compute_us", {{"p99", 3.0}}},      {"inputs", nlohmann::json::object()}};
}

/// A real-time run's facts at `rate_hz` with `followers` followers.
DistributedFacts RealtimeFacts(double rate_hz, int followers) {
  DistributedFacts f;
  f.mode = Mode::kRealtime;
  f.rate_hz = rate_hz;
  f.followers = followers;
  return f;
}

TEST(RunReport, NamesTheWorstProcessAndAnOverload) {
  DistributedFacts f = RealtimeFacts(1000, 1);
  f.periods = 100;
  f.run_seconds = 0.5;
  f.processes = {{"leader", 1, "h", "exited with code 0", "done", 99, "", 0.0, 0, ""},
                 {"follower-1", 2, "h", "exited with code 0", "done", 99, "", 0.0, 0, ""},
                 {"plant", 3, "h", "exited with code 0", "done", 99, "", 0.0, 0, ""}};
  f.loops = {
      {"leader", Loop(0.01, 50, "fifo")}, {"follower-1", Loop(0.08, 20, "fifo")}, {"plant", Loop(0.02, 90, "refused")}};
  const nlohmann::json sum = AddDistributedFacts({{"steady_state", {}}}, f);
  EXPECT_EQ(sum["loop"]["deadline_overrun_process"], "follower-1");
  EXPECT_EQ(sum["loop"]["jitter_p99_process"], "plant");
  EXPECT_TRUE(sum["loop"]["overloaded"].get<bool>());  // 8 % > kOverloadedRatio
  EXPECT_EQ(sum["distributed"]["periods_per_second"], 200.0);
  ASSERT_EQ(sum["processes"].size(), 3u);
  EXPECT_EQ(sum["processes"][1]["log"], "logs/follower-1.log");
  EXPECT_TRUE(sum["processes"][2].contains("loop"));
  f.loops["follower-1"] = Loop(0.04, 20, "fifo");
  EXPECT_FALSE(AddDistributedFacts({}, f)["loop"]["overloaded"].get<bool>());
  // 8 % of a short run, but only 3 periods: start-up, not an overload.
  f.loops["follower-1"] = Loop(0.08, 20, "fifo", 3);
  EXPECT_FALSE(AddDistributedFacts({}, f)["loop"]["overloaded"].get<bool>());
  EXPECT_FALSE(WorstOverrun(f).Overloaded());
}

/// A plant's loop.json inputs with these control latenesses [ms] (p99, max) per input, each
/// with a transit p99 of 10 ms more.
nlohmann::json PlantLoop(const std::vector<std::pair<double, double>>& late_ms) {
  nlohmann::json loop = Loop(0.0, 10, "fifo");
  for (std::size_t a = 0; a < late_ms.size(); ++a) {
    auto& in = loop["inputs"]["ftc/control/" + std::to_string(a)];
    in["lateness_us"] = {
        {"p50", -100.0}, {"p99", 1e3 * late_ms[a].first}, {"max", 1e3 * late_ms[a].second}, {"count", 50}};
    in["transit_us"] = {{"p50", 100.0}, {"p99", 1e3 * (late_ms[a].first + 10.0)}, {"max", 0.0}, {"count", 50}};
  }
  return loop;
}

// Each period of lead sends a control h earlier, so a p99 lateness L needs D + ceil(L / h).
// By hand at 100 Hz (h = 10 ms): 12 ms late with D = 1 needs 1 + 2 = 3; 3 ms early with D = 3 is
// covered and D = 3 stays (ceil(-0.3) = 0); 15 ms early with D = 3 would be covered by 2
// (ceil(-1.5) = -1); 45 ms late with D = 3 needs 8, more than the 6 there are.
TEST(ControlDelay, SaysWhetherTheLeadCoveredTheLatestControlAndWhichWould) {
  ControlDelay d = MeasureControlDelay(PlantLoop({{-4.0, 1.0}, {12.0, 13.0}, {5.0, 20.0}}), 1, 0.01);
  ASSERT_TRUE(d.measured);
  EXPECT_EQ(d.input, "ftc/control/1");  // the largest p99
  EXPECT_DOUBLE_EQ(d.late_p99_ms, 12.0);
  EXPECT_DOUBLE_EQ(d.late_max_ms, 20.0);     // the largest max, of another input
  EXPECT_DOUBLE_EQ(d.transit_p99_ms, 22.0);  // the largest transit p99
  EXPECT_EQ(d.samples, 150);
  EXPECT_FALSE(d.Covered());
  EXPECT_EQ(d.LeadForP99(), 3);
  const std::string late = ControlDelayLine(d);
  EXPECT_NE(late.find("reached the plant 12.00 ms after they were due (ftc/control/1; worst 20.00 ms late; "
                      "transit p99 22.00 ms)"),
            std::string::npos)
      << late;
  EXPECT_NE(late.find("--control-lead 1 did NOT cover it; --control-lead 3 would"), std::string::npos) << late;
  nlohmann::json j = ControlDelayJson(d);
  EXPECT_EQ(j["covered"], false);
  EXPECT_EQ(j["control_lead_for_p99"], 3);
  EXPECT_EQ(j["coverable"], true);

  d = MeasureControlDelay(PlantLoop({{-3.0, 1.0}}), 3, 0.01);
  EXPECT_TRUE(d.Covered());
  EXPECT_EQ(d.LeadForP99(), 3);
  EXPECT_NE(ControlDelayLine(d).find("3.00 ms before they were due"), std::string::npos) << ControlDelayLine(d);
  EXPECT_NE(ControlDelayLine(d).find("--control-lead 3 covered it"), std::string::npos);
  EXPECT_EQ(MeasureControlDelay(PlantLoop({{-15.0, 1.0}}), 3, 0.01).LeadForP99(), 2);

  d = MeasureControlDelay(PlantLoop({{45.0, 90.0}}), 3, 0.01);
  EXPECT_EQ(d.LeadForP99(), 8);
  EXPECT_NE(ControlDelayLine(d).find("did NOT cover it, and no lead up to 6 would"), std::string::npos)
      << ControlDelayLine(d);
  j = ControlDelayJson(d);
  EXPECT_EQ(j["control_lead_for_p99"], 6);
  EXPECT_EQ(j["coverable"], false);

  // Nothing measured (no lateness, as from an older build or a plant with no controls): no line.
  EXPECT_FALSE(MeasureControlDelay(Loop(0.0, 10, "fifo"), 3, 0.01).measured);
  EXPECT_EQ(ControlDelayLine(MeasureControlDelay(Loop(0.0, 10, "fifo"), 3, 0.01)), "");
}

TEST(RunReport, ARealTimeRunSaysItsControlDelay) {
  DistributedFacts f = RealtimeFacts(100, 2);
  f.control_lead = 1;
  f.processes = {{"plant", 3, "h", "exited with code 0", "done", 99, "", 0.0, 0, ""}};
  f.loops = {{"plant", PlantLoop({{-5.0, 1.0}, {8.0, 25.0}, {3.0, 4.0}})}};
  const nlohmann::json sum = AddDistributedFacts({{"steady_state", {}}}, f);
  ASSERT_TRUE(sum.contains("control_delay"));
  EXPECT_EQ(sum["control_delay"]["input"], "ftc/control/1");
  EXPECT_EQ(sum["control_delay"]["covered"], false);
  EXPECT_EQ(sum["control_delay"]["control_lead_for_p99"], 2);  // 1 + ceil(8 / 10)
  f.mode = Mode::kLockstep;
  EXPECT_FALSE(AddDistributedFacts({}, f).contains("control_delay"));
}

TEST(RunReport, LockstepHasNoLoopSection) {
  DistributedFacts f;
  f.mode = Mode::kLockstep;
  f.processes = {{"leader", 1, "h", "exited with code 0", "done", 9, "", 0.0, 0, ""}};
  const nlohmann::json sum = AddDistributedFacts({}, f);
  EXPECT_FALSE(sum.contains("loop"));
  EXPECT_EQ(sum["processes"][0]["exit"], "exited with code 0");
}

}  // namespace
}  // namespace ftc
