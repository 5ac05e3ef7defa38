#include "ftc/run_output.h"

#include <gtest/gtest.h>

#include <optional>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ftc {
namespace {

std::filesystem::path TempPath() {
  return std::filesystem::temp_directory_path() / ("ftc_io_test_" + std::to_string(::getpid()));
}

std::string TempDir() {
  std::filesystem::create_directories(TempPath());
  return TempPath().string();
}

/// The scratch directory goes when the test binary ends.
const struct RemoveAtExit {
  ~RemoveAtExit() {
    std::error_code ec;
    std::filesystem::remove_all(TempPath(), ec);
  }
} kRemoveAtExit;

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST(TrajectoryWriter, HeaderSamplingAndExactNumbers) {
  Scenario s = PaperExample();
  s.simulation.duration = 0.01;  // 1000 periods of 1e-5, rows every 100 + final
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const std::string path = TempDir() + "/trajectory.csv";
  TrajectoryWriter w(path, s);
  const SimulationResult r = Simulate(s, d, g, w);
  w.Close();
  ASSERT_TRUE(r.completed);
  const auto lines = Lines(path);
  ASSERT_EQ(lines.size(), 1u + 11u);
  EXPECT_EQ(lines[0],
            "t,x0,v0,x1,x2,x3,x4,x5,v1,v2,v3,v4,v5,xhat1,xhat2,xhat3,xhat4,xhat5,vhat1,vhat2,vhat3,vhat4,vhat5,u1,u2,"
            "u3,u4,u5");
  EXPECT_EQ(lines[1].substr(0, 6), "0,-1,0");
  // Numbers round-trip: parse the xhat3 column of the first row back exactly.
  std::stringstream row(lines[1]);
  std::vector<double> values;
  for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
  EXPECT_EQ(values[3 + 10 + 2], 4.57);
  EXPECT_EQ(w.metrics().periods(), 1001);
}

TEST(Summary, NamesEveryRequiredField) {
  const Scenario s = PaperExample();
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  RunMetrics m = MakeRunMetrics(s);
  RunStatus st;
  st.mode = "simulate";
  st.completed = false;
  st.reason = "diverged at t = 1 s";
  const auto j = BuildSummary(s, d, m, st);
  for (const char* key : {"protocol", "mode", "dt", "tolerance", "settling_time", "bound", "slack", "bounds_met",
                          "gains", "conditions", "partial", "partial_reason", "steady_state"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"observer_velocity", "observer_position", "tracking"}) {
    EXPECT_TRUE(j["settling_time"].contains(key));
    EXPECT_TRUE(j["bound"].contains(key));
    EXPECT_TRUE(j["slack"].contains(key));
  }
  EXPECT_TRUE(j["partial"].get<bool>());
  EXPECT_EQ(j["partial_reason"], "diverged at t = 1 s");
  EXPECT_TRUE(j["settling_time"]["tracking"].is_null());  // nothing recorded: not settled
  // Nothing recorded: no bound was reached, so none is judged, and the steady state that no
  // period measured is null, not 0.
  for (const char* key : {"observer_velocity", "observer_position", "tracking", "all"})
    EXPECT_TRUE(j["bounds_met"][key].is_null()) << key << ": " << j["bounds_met"];
  EXPECT_EQ(j["steady_state"]["periods"], 0);
  for (const char* key : {"position", "velocity", "position_estimate", "velocity_estimate"})
    EXPECT_TRUE(j["steady_state"][key].is_null()) << key;
  EXPECT_NEAR(j["gains"]["kappa_v"].get<double>(), 859.37, 0.01);
}

/// A horizon shorter than a bound that was not reached says so: bounds_met is null there (not
/// false), and the table names the bound and the horizon; once the horizon passes a bound, an
/// unsettled error is a failure.
TEST(Summary, AHorizonShorterThanTheBoundIsUndeterminedNotAFailure) {
  Scenario s = PaperExample();
  s.simulation.duration = 0.05;  // below every bound: 0.1, 1.0 and 2.414 s
  const Design d = ComputeDesign(s, BuildGraphModel(s.graph));
  RunStatus st;
  st.mode = "simulate";
  st.completed = true;
  RunMetrics m = MakeRunMetrics(s);
  auto j = BuildSummary(s, d, m, st);
  EXPECT_TRUE(j["bounds_met"]["tracking"].is_null());
  EXPECT_TRUE(j["bounds_met"]["all"].is_null());
  const std::string table = FormatSettlingTable(j);
  EXPECT_NE(table.find("bounds met (corrected): undetermined: s(v~) not reached by t = 0.05 s; bound 0.10 s"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("s(e) not reached by t = 0.05 s; bound 2.41 s"), std::string::npos) << table;
  EXPECT_NE(table.find("not by 0.05 s"), std::string::npos) << table;

  s.simulation.duration = 0.5;  // past the velocity bound of 0.1 s, not the others
  j = BuildSummary(s, d, MakeRunMetrics(s), st);
  EXPECT_FALSE(j["bounds_met"]["observer_velocity"].get<bool>());
  EXPECT_TRUE(j["bounds_met"]["observer_position"].is_null());
  EXPECT_FALSE(j["bounds_met"]["all"].get<bool>());
  EXPECT_NE(FormatSettlingTable(j).find("bounds met (corrected): NO"), std::string::npos);
}

TEST(Summary, AtomicWriteReplacesThePlaceholder) {
  const std::string path = TempDir() + "/summary.json";
  WriteJsonAtomic(path, PartialPlaceholder("simulate"));
  EXPECT_NE(Lines(path)[0].find('{'), std::string::npos);
  WriteJsonAtomic(path, nlohmann::json{{"partial", false}});
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["partial"].get<bool>());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_THROW(WriteJsonAtomic("/nonexistent/dir/summary.json", j), std::runtime_error);
}

// The placeholder reserves its blocks, so that a disk that fills later can still be told, in
// the same file, that the run is partial and why.
TEST(Summary, ThePlaceholderCanBeOverwrittenInPlace) {
  const std::string path = TempDir() + "/summary.json";
  WritePlaceholderSummary(path, "lockstep");
  EXPECT_EQ(std::filesystem::file_size(path), kSummaryReserve);
  {
    std::ifstream in(path);
    EXPECT_TRUE(nlohmann::json::parse(in)["partial"].get<bool>());  // trailing spaces are valid JSON
  }
  const nlohmann::json j = {{"partial", true}, {"partial_reason", "writing trajectory.csv: No space left on device"}};
  EXPECT_EQ(OverwriteSummaryInPlace(path, j), "");
  EXPECT_EQ(std::filesystem::file_size(path), kSummaryReserve);  // no new block
  std::ifstream in(path);
  EXPECT_EQ(nlohmann::json::parse(in), j);
  const nlohmann::json big = {{"partial_reason", std::string(kSummaryReserve, 'x')}};
  EXPECT_NE(OverwriteSummaryInPlace(path, big).find("too small"), std::string::npos);
}

TEST(SettlingMeter, LastExceedanceDefinesTheTime) {
  SettlingMeter m(0.1);
  m.Add(0, 1.0);
  m.Add(1, 0.05);
  m.Add(2, 0.2);  // exceeds again
  m.Add(3, 0.01);
  m.Add(4, 0.0);
  EXPECT_EQ(m.Time(0.5), std::optional<double>(1.5));  // first period after k = 2
  m.Add(5, 0.3);
  EXPECT_FALSE(m.Time(0.5).has_value());  // still exceeding at the end
  SettlingMeter never(0.1);
  never.Add(0, 0.0);
  EXPECT_EQ(never.Time(1.0), std::optional<double>(0.0));
  SettlingMeter nan(0.1);
  nan.Add(0, std::nan(""));
  nan.Add(1, 0.0);
  EXPECT_EQ(nan.Time(1.0), std::optional<double>(1.0));  // NaN counts as exceeding
}

}  // namespace
}  // namespace ftc

#include "ftc/loop_stats.h"

namespace ftc {
namespace {

TEST(LoopStats, PercentilesAndRatios) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  const Percentiles p = ComputePercentiles(v);
  EXPECT_EQ(p.p50, 50.0);
  EXPECT_EQ(p.p99, 99.0);
  EXPECT_EQ(p.max, 100.0);
  LoopStats s;
  for (int i = 0; i < 9; ++i) s.Period(i, 1.0, 2.0, i == 3);
  s.Input("plant", 40.0, LoopStats::InputStatus::kOnTime);
  s.Input("plant", 0.0, LoopStats::InputStatus::kMissing, 2);
  s.Period(9, 1.0, 2.0, false);
  const auto j = s.ToJson(1000.0);
  EXPECT_EQ(j["periods"], 10);
  EXPECT_DOUBLE_EQ(j["deadline_overrun_ratio"].get<double>(), 0.1);
  EXPECT_EQ(j["inputs"]["plant"]["missing"], 1);
  EXPECT_DOUBLE_EQ(j["input_wait_us"]["p50"].get<double>(), 1.0);
  // The timeline names the late input in the period it was late (the last one, index 9).
  const std::string csv = s.TimelineCsv();
  EXPECT_EQ(csv.rfind("k,wake_late_us,input_wait_us,compute_us,late_inputs\n", 0), 0u);
  EXPECT_NE(csv.find("\n3,3.0,1.0,2.0,\n"), std::string::npos);
  EXPECT_NE(csv.find("\n9,9.0,1.0,2.0,plant\n"), std::string::npos);
  EXPECT_EQ(j["inputs"]["plant"]["age_us"]["count"], 1);
  EXPECT_EQ(j["inputs"]["plant"]["stale"], 0);
  EXPECT_EQ(j["inputs"]["plant"]["rejected"], 2);
}

TEST(LoopStats, LateIsStaleMissingIsNotAndSchedulingIsAField) {
  LoopStats s;
  s.Input("est", 120.0, LoopStats::InputStatus::kLate, 0);
  s.Input("est", 0.0, LoopStats::InputStatus::kMissing, 1);
  s.Input("est", 30.0, LoopStats::InputStatus::kOnTime, 3);
  s.Input("est", 40.0, LoopStats::InputStatus::kOnTime, 1);  // a count never goes down
  s.Period(1.0, 1.0, 1.0, false);
  s.SetScheduling("refused", "SCHED_FIFO refused (Operation not permitted)");
  const auto j = s.ToJson(500.0);
  const auto& e = j["inputs"]["est"];
  EXPECT_EQ(e["stale"], 1);
  EXPECT_EQ(e["missing"], 1);
  EXPECT_EQ(e["rejected"], 3);
  EXPECT_EQ(e["age_us"]["count"], 3);  // the missing one has no age
  EXPECT_DOUBLE_EQ(e["age_us"]["max"].get<double>(), 120.0);
  EXPECT_EQ(j["scheduling"], "refused");
  EXPECT_EQ(j["note"], "SCHED_FIFO refused (Operation not permitted)");
}

// Transit (arrival - send stamp) is its own distribution, one value per sample held, beside
// the age of the sample each period used.
TEST(LoopStats, TransitIsCountedPerSampleApartFromAge) {
  LoopStats s;
  for (int i = 1; i <= 100; ++i) {
    s.Input("ftc/control/1", 1000.0, LoopStats::InputStatus::kOnTime);
    s.Transit("ftc/control/1", 10.0 * i);
  }
  s.Input("ftc/control/1", 1000.0, LoopStats::InputStatus::kLate);  // held again: no new transit
  s.Period(1.0, 1.0, 1.0, false);
  const nlohmann::json j = s.ToJson(100.0);
  const auto& c = j["inputs"]["ftc/control/1"];
  EXPECT_EQ(c["transit_us"]["count"], 100);
  EXPECT_DOUBLE_EQ(c["transit_us"]["p50"].get<double>(), 500.0);
  EXPECT_DOUBLE_EQ(c["transit_us"]["p99"].get<double>(), 990.0);
  EXPECT_DOUBLE_EQ(c["transit_us"]["max"].get<double>(), 1000.0);
  EXPECT_EQ(c["age_us"]["count"], 101);
  EXPECT_DOUBLE_EQ(c["age_us"]["max"].get<double>(), 1000.0);
}

TEST(LoopStats, OutagesAreRunsOfMissingPeriodsAndIsolationIsSaidOnce) {
  // Periods 0..9 of one input: on time, missing over 2..4 and from 8 to the end.
  LoopStats s;
  const bool missing[10] = {false, false, true, true, true, false, false, false, true, true};
  int said = 0, back = 0;
  for (bool m : missing) {
    s.Input("ftc/est/2", 10.0, m ? LoopStats::InputStatus::kMissing : LoopStats::InputStatus::kOnTime);
    const LoopStats::Reach r = s.Isolated(m);
    said += r == LoopStats::Reach::kCutOff ? 1 : 0;
    back += r == LoopStats::Reach::kBack ? 1 : 0;
    s.Period(1.0, 1.0, 1.0, false);
  }
  const auto j = s.ToJson(1000.0);
  EXPECT_EQ(j["inputs"]["ftc/est/2"]["outage_count"], 2);
  EXPECT_EQ(j["inputs"]["ftc/est/2"]["outages"], nlohmann::json::parse("[[2, 5], [8, null]]"));
  EXPECT_EQ(j["isolated"], nlohmann::json::parse("[[2, 5], [8, null]]"));
  EXPECT_EQ(said, 2);  // once per run, at its first period
  EXPECT_EQ(back, 1);  // at period 5; the second run lasts to the end
}

}  // namespace
}  // namespace ftc
