// The collector merges record files written here (with the agents' own RecordWriter) into
// trajectory.csv, and says which file is missing or short; the report adds what a
// distributed run has to summary.json and names the worst real-time process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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
    m = CollectRecords(s, d.path.string(), "lockstep", w);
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
  const MergeResult m = CollectRecords(s, d.path.string(), "lockstep", w);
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
  const MergeResult m = CollectRecords(s, d.path.string(), "lockstep", w);
  EXPECT_EQ(m.periods, 0);
  EXPECT_NE(m.problem.find("follower-2.bin"), std::string::npos) << m.problem;
}

TEST(CollectRecords, RealTimeNeedsThePlantsRecord) {
  const Scenario s = Small();
  RunDir d;
  WriteRecords(d, s, 5, 5);
  TrajectoryWriter w(d / "trajectory.csv", s);
  const MergeResult m = CollectRecords(s, d.path.string(), "realtime", w);
  EXPECT_NE(m.problem.find("plant.bin"), std::string::npos) << m.problem;
}

nlohmann::json Loop(double overrun, double p99, const std::string& scheduling, long long overruns = 80) {
  return {{"deadline_overrun_ratio", overrun}, {"deadline_overruns", overruns},
          {"scheduling", scheduling},          {"jitter_us", {{"p50", 1.0}, {"p99", p99}, {"max", 2 * p99}}},
          {"compute_us", {{"p99", 3.0}}},      {"inputs", nlohmann::json::object()}};
}

TEST(RunReport, NamesTheWorstProcessAndAnOverload) {
  DistributedFacts f;
  f.mode = "realtime";
  f.rate_hz = 1000;
  f.followers = 1;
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

TEST(RunReport, LockstepHasNoLoopSection) {
  DistributedFacts f;
  f.mode = "lockstep";
  f.processes = {{"leader", 1, "h", "exited with code 0", "done", 9, "", 0.0, 0, ""}};
  const nlohmann::json sum = AddDistributedFacts({}, f);
  EXPECT_FALSE(sum.contains("loop"));
  EXPECT_EQ(sum["processes"][0]["exit"], "exited with code 0");
}

}  // namespace
}  // namespace ftc
