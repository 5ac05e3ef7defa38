#include "ftc/collect_command.h"

#include "ftc/logging.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ftc/cli_common.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/run_collect.h"
#include "ftc/run_output.h"
#include "ftc/scenario_yaml.h"

namespace ftc {

namespace {
/// What run.json says (written when the processes were started, and on every loss).
struct RunFacts {
  Mode mode = Mode::kLockstep;
  std::vector<int> lost;  ///< followers the run went on without (--on-agent-loss continue)
};

RunFacts ReadRunJson(const std::string& dir) {
  const std::string path = dir + "/run.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read it: is " + dir + " the directory of an `ftc run`?");
  try {
    const auto run = nlohmann::json::parse(in);
    RunFacts f;
    const std::string mode = run.at("mode").get<std::string>();
    const std::optional<Mode> m = ParseEnum<Mode>(mode);
    if (!m) throw std::runtime_error("mode '" + mode + "' (" + EnumChoices<Mode>(" or ") + ")");
    f.mode = *m;
    for (const auto& l : run.value("lost", nlohmann::json::array())) {
      f.lost.push_back(l.at("follower").get<int>());
    }
    return f;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not the run.json of an `ftc run` (" + e.what() + ")");
  }
}
}  // namespace

int RunCollect(const std::string& dir, bool quiet) {
  if (!std::filesystem::is_directory(dir)) throw std::runtime_error(dir + ": not a directory");
  const RunFacts run = ReadRunJson(dir);
  const Mode mode = run.mode;
  const Scenario s = LoadScenarioFile(dir + "/scenario.yaml");  // the run's own, period included
  for (int i : run.lost) {
    if (i < 1 || i > s.n())
      throw std::runtime_error(dir + "/run.json: lost follower " + std::to_string(i) + " is not one of 1.." +
                               std::to_string(s.n()));
  }
  // Written beside, then renamed: an interrupted collect leaves the old files as they were.
  const std::string csv = dir + "/trajectory.csv";
  const CollectedRun collected = CollectRun(s, dir, mode, csv + ".tmp", run.lost);
  const MergeResult& merged = collected.merged;
  const std::string& write_error = collected.write_error;
  if (!write_error.empty()) {
    std::filesystem::remove(csv + ".tmp");
    std::filesystem::remove(csv + ".tmp.partial");  // RowFile's name for a file cut short
  } else {
    std::filesystem::rename(csv + ".tmp", csv);
    std::filesystem::remove(csv + ".partial");  // the run's own, cut short by a full disk
  }
  RunStatus st;
  st.mode = EnumName(mode);
  st.periods = merged.periods;
  if (!write_error.empty()) throw std::runtime_error(write_error);  // the old files stay as they were
  st.completed = merged.problem.empty();
  st.reason = st.completed ? "" : "rebuilt by ftc collect from the records: " + merged.problem;
  nlohmann::json summary = collected.summary(st);
  summary["collected"] = {{"by", "ftc collect"}, {"records", dir + "/records"}};
  if (!run.lost.empty()) {
    summary["lost_followers"] = run.lost;  // run.json's list; the reasons are in the run's own summary and logs
    std::vector<int> judged;
    for (int i = 1; i <= s.n(); ++i) {
      if (std::find(run.lost.begin(), run.lost.end(), i) == run.lost.end()) judged.push_back(i);
    }
    summary["judged_followers"] = judged;
  }
  WriteJsonAtomic(dir + "/summary.json", summary);
  if (!quiet) {
    std::printf("%s", FormatSettlingTable(summary).c_str());
    std::printf("ftc collect: %lld of %lld periods from %s/records; wrote %s and summary.json\n", merged.periods,
                s.Steps() + 1, dir.c_str(), csv.c_str());
  }
  if (!st.completed) {
    Logf(Level::kWarn, "ftc collect: partial: %s\n", merged.problem.c_str());
    return kExitPartial;
  }
  return kExitOk;
}

}  // namespace ftc
