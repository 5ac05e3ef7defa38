#include "ftc/simulate_command.h"

#include <chrono>
#include <cstdio>

#include "ftc/cli_common.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/run_output.h"
#include "ftc/simulator.h"

namespace ftc {

int RunSimulate(const Scenario& s, const std::string& out_dir_flag, bool quiet, std::string* used_dir) {
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const std::string dir = PrepareOutputDir(out_dir_flag, "simulate", s);
  if (used_dir != nullptr) *used_dir = dir;
  WriteJsonAtomic(dir + "/summary.json", PartialPlaceholder("simulate"));
  TrajectoryWriter writer(dir + "/trajectory.csv", s);
  const auto start = std::chrono::steady_clock::now();
  const SimulationResult r = Simulate(s, d, g, writer, [] { return g_stop_requested.load(); });
  writer.Close();
  if (!writer.error().empty()) std::fprintf(stderr, "ftc simulate: %s\n", writer.error().c_str());
  RunStatus st;
  st.mode = "simulate";
  st.completed = r.completed && writer.error().empty();
  st.reason = r.stop_reason.empty() ? writer.error() : r.stop_reason;
  st.periods = r.periods;
  st.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto summary = BuildSummary(s, d, writer.metrics(), st);
  WriteJsonAtomic(dir + "/summary.json", summary);
  if (!quiet) {
    std::printf("%s", FormatSettlingTable(summary).c_str());
    std::printf("wrote %s/trajectory.csv (%lld rows) and %s/summary.json in %.2f s\n", dir.c_str(), writer.rows(),
                dir.c_str(), st.wall_seconds);
  }
  if (!st.completed) {
    std::fprintf(stderr, "ftc simulate: %s\n", st.reason.c_str());
    return kExitPartial;
  }
  return kExitOk;
}

}  // namespace ftc
