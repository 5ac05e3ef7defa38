#include "ftc/run_collect.h"

#include <algorithm>
#include <fstream>

namespace ftc {

MergeResult CollectRecords(const Scenario& s, const std::string& dir, const std::string& mode, TrajectoryWriter& writer,
                           const std::vector<int>& lost) {
  const std::string rec = dir + "/records/";
  const RecordFile leader = ReadRecordFile(rec + "leader.bin");
  std::vector<RecordFile> followers;
  for (int i = 1; i <= s.n(); ++i) followers.push_back(ReadRecordFile(rec + "follower-" + std::to_string(i) + ".bin"));
  const bool realtime = mode == "realtime";
  RecordFile plant;
  if (realtime) plant = ReadRecordFile(rec + "plant.bin");
  MergeResult merged;
  merged.problem = leader.error;
  for (const auto& f : followers) {
    if (merged.problem.empty()) merged.problem = f.error;
  }
  if (merged.problem.empty() && realtime) merged.problem = plant.error;
  if (!merged.problem.empty()) return merged;
  if (!lost.empty()) {
    std::vector<int> judged;
    for (int i = 1; i <= s.n(); ++i) {
      if (std::find(lost.begin(), lost.end(), i) == lost.end()) judged.push_back(i);
    }
    writer.JudgeOnly(judged);
  }
  return MergeRecords(s, leader, followers, writer, realtime ? &plant : nullptr, lost);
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
