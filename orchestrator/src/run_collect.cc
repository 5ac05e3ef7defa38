#include "ftc/run_collect.h"

#include <algorithm>
#include <fstream>
#include <memory>

#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/simulator.h"

namespace ftc {

namespace {
/// What every process of a run recorded, read from <dir>/records; `problem` names the first
/// file that is missing or damaged.
struct RunRecords {
  RecordFile leader;
  std::vector<RecordFile> followers;
  RecordFile plant;
  bool realtime = false;
  std::string problem;
};

RunRecords ReadRunRecords(const Scenario& s, const std::string& dir, Mode mode) {
  const std::string rec = dir + "/records/";
  RunRecords r;
  r.leader = ReadRecordFile(rec + "leader.bin");
  for (int i = 1; i <= s.n(); ++i)
    r.followers.push_back(ReadRecordFile(rec + "follower-" + std::to_string(i) + ".bin"));
  r.realtime = mode == Mode::kRealtime;
  if (r.realtime) r.plant = ReadRecordFile(rec + "plant.bin");
  r.problem = r.leader.error;
  for (const auto& f : r.followers) {
    if (r.problem.empty()) r.problem = f.error;
  }
  if (r.problem.empty() && r.realtime) r.problem = r.plant.error;
  return r;
}
}  // namespace

namespace {
/// The followers 1..n that are not in `lost`.
std::vector<int> Judged(int n, const std::vector<int>& lost) {
  std::vector<int> judged;
  for (int i = 1; i <= n; ++i) {
    if (std::find(lost.begin(), lost.end(), i) == lost.end()) judged.push_back(i);
  }
  return judged;
}
}  // namespace

MergeResult CollectRecords(const Scenario& s, const std::string& dir, Mode mode, TrajectoryWriter& writer,
                           const std::vector<int>& lost) {
  const RunRecords r = ReadRunRecords(s, dir, mode);
  MergeResult merged;
  merged.problem = r.problem;
  if (!merged.problem.empty()) return merged;
  if (!lost.empty()) writer.JudgeOnly(Judged(s.n(), lost));
  return MergeRecords(s, r.leader, r.followers, writer, r.realtime ? &r.plant : nullptr, lost);
}

MergeResult CollectAxesRecords(const Scenario& s, const std::string& dir, Mode mode, AxesTrajectoryWriter& writer,
                               const std::vector<int>& lost) {
  const RunRecords r = ReadRunRecords(s, dir, mode);
  MergeResult merged;
  merged.problem = r.problem;
  if (!merged.problem.empty()) return merged;
  if (!lost.empty()) writer.JudgeOnly(Judged(s.n(), lost));
  return MergeAxesRecords(s, r.leader, r.followers, writer, r.realtime ? &r.plant : nullptr, lost);
}

CollectedRun CollectRun(const Scenario& s, const std::string& dir, Mode mode, const std::string& csv,
                        const std::vector<int>& lost) {
  const GraphModel g = BuildGraphModel(s.graph);
  CollectedRun c;
  if (s.dimension() > 1) {
    auto writer = std::make_shared<AxesTrajectoryWriter>(csv, s);
    c.merged = CollectAxesRecords(s, dir, mode, *writer, lost);
    writer->Close();
    c.write_error = writer->error();
    c.summary = [s, writer, designs = ComputeAxisDesigns(s, g)](const RunStatus& st) {
      return BuildAxesSummary(s, designs, *writer, st);
    };
    return c;
  }
  auto writer = std::make_shared<TrajectoryWriter>(csv, s);
  c.merged = CollectRecords(s, dir, mode, *writer, lost);
  writer->Close();
  c.write_error = writer->error();
  c.summary = [s, writer, d = ComputeDesign(s, g)](const RunStatus& st) {
    return BuildSummary(s, d, writer->metrics(), st);
  };
  return c;
}

nlohmann::json ReadLoopStats(const std::string& dir, const std::vector<std::string>& names) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& name : names) {
    std::ifstream in(dir + "/records/" + name + ".loop.json");
    if (!in) continue;
    try {
      nlohmann::json loop;
      in >> loop;
      // The fields the report reads; a file without them is as good as none.
      (void)loop.at("deadline_overrun_ratio").get<double>();
      (void)loop.at("jitter_us").at("p99").get<double>();
      out[name] = loop;
    } catch (const std::exception&) {
      continue;
    }
  }
  return out;
}

}  // namespace ftc
