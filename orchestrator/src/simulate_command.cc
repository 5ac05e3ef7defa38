#include "ftc/simulate_command.h"

#include "ftc/logging.h"

#include <vector>

#include "ftc/axes_output.h"

#include <chrono>
#include <cstdio>

#include "ftc/cli_common.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/link_spec.h"
#include "ftc/networked_simulator.h"
#include "ftc/run_output.h"
#include "ftc/simulator.h"

namespace ftc {

namespace {

/// The run's status from the simulator's result and the trajectory file's first write error
/// (logged here), timed from `start`.
RunStatus SimulateStatus(const SimulationResult& r, const std::string& write_error,
                         std::chrono::steady_clock::time_point start) {
  if (!write_error.empty()) Logf(Level::kError, "ftc simulate: %s\n", write_error.c_str());
  RunStatus st;
  st.mode = "simulate";
  st.completed = r.completed && write_error.empty();
  st.reason = r.stop_reason.empty() ? write_error : r.stop_reason;
  st.periods = r.periods;
  st.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return st;
}

/// kExitOk, or kExitPartial with the reason logged.
int ExitOf(const RunStatus& st) {
  if (st.completed) return kExitOk;
  Logf(Level::kError, "ftc simulate: %s\n", st.reason.c_str());
  return kExitPartial;
}

/// summary.json's `network`: the model and what it did (--network).
nlohmann::json NetworkJson(const LinkModel& model, const NetworkOptions& net, const NetworkTally& tally) {
  return {{"model", FormatLinkModel(model)},
          {"stale_after", net.stale_after_s},
          {"control_lead", net.control_lead},
          {"schedule", "ftc run --mode realtime's (core/realtime_step.h), zero compute time"},
          {"samples_sent", tally.sent},
          {"samples_lost", tally.lost},
          {"samples_overtaken", tally.overtaken},
          {"inputs_late", tally.late},
          {"inputs_missing", tally.missing},
          {"follower_periods_cut_off", tally.cut_off}};
}

/// The terminal's lines of what the network did, and the steady state it left.
void PrintNetwork(const LinkModel& model, const NetworkTally& tally, const RunMetrics& m) {
  const SteadyState& ss = m.steady();
  std::printf(
      "network %s: %lld of %lld samples lost, %lld overtaken (dropped on arrival after a later one); %lld inputs "
      "late (carried to t_k), %lld missing\n",
      FormatLinkModel(model).c_str(), tally.lost, tally.sent, tally.overtaken, tally.late, tally.missing);
  if (tally.cut_off > 0)
    std::printf("cut off: %lld follower-periods had no usable sample from the leader or any neighbour\n",
                tally.cut_off);
  std::printf(
      "steady state (t >= %.3f s): max |x - x0| = %.3g, |v - v0| = %.3g, |xhat - x0| = %.3g, |vhat - v0| = %.3g\n",
      m.steady_from(), ss.position, ss.velocity, ss.position_estimate, ss.velocity_estimate);
}

/// Agents in R^d (dimension: d > 1, docs/dimensions.md): every axis in one period loop, or with
/// --network every axis over the one network (SimulateNetworkedAxes).
int RunSimulateAxes(const Scenario& s, const std::string& out_dir_flag, bool quiet, std::string* used_dir,
                    const NetworkOptions& net) {
  const GraphModel g = BuildGraphModel(s.graph);
  const std::vector<Design> designs = ComputeAxisDesigns(s, g);
  const bool networked = !net.model.empty();
  const std::string dir = PrepareOutputDir(out_dir_flag, networked ? "simulate-network" : "simulate", s);
  if (used_dir != nullptr) *used_dir = dir;
  WriteJsonAtomic(dir + "/summary.json", PartialPlaceholder("simulate"));
  AxesTrajectoryWriter writer(dir + "/trajectory.csv", s);
  const auto start = std::chrono::steady_clock::now();
  auto stop = [] { return g_stop_requested.load(); };
  SimulationResult r;
  NetworkTally tally;
  LinkModel model;
  if (networked) {
    model = ParseLinkModel(net.model);
    const NetworkedResult nr =
        SimulateNetworkedAxes(s, designs, g, model, {net.stale_after_s, net.control_lead}, writer, stop);
    r = nr.run;
    tally = nr.tally;
  } else {
    r = SimulateAxes(s, designs, g, writer, stop);
  }
  writer.Close();
  const RunStatus st = SimulateStatus(r, writer.error(), start);
  nlohmann::json summary = BuildAxesSummary(s, designs, writer, st);
  if (networked) summary["network"] = NetworkJson(model, net, tally);
  WriteJsonAtomic(dir + "/summary.json", summary);
  if (!quiet) {
    std::printf("%s", FormatSettlingTable(summary).c_str());
    if (networked) PrintNetwork(model, tally, writer.Merged());
    std::printf("wrote %s/trajectory.csv (%lld rows) and %s/summary.json in %.2f s\n", dir.c_str(), writer.rows(),
                dir.c_str(), st.wall_seconds);
  }
  return ExitOf(st);
}

}  // namespace

int RunSimulate(const Scenario& s, const std::string& out_dir_flag, bool quiet, std::string* used_dir,
                const NetworkOptions& net) {
  if (s.dimension() > 1) return RunSimulateAxes(s, out_dir_flag, quiet, used_dir, net);
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const bool networked = !net.model.empty();
  const std::string dir = PrepareOutputDir(out_dir_flag, networked ? "simulate-network" : "simulate", s);
  if (used_dir != nullptr) *used_dir = dir;
  WriteJsonAtomic(dir + "/summary.json", PartialPlaceholder("simulate"));
  TrajectoryWriter writer(dir + "/trajectory.csv", s);
  const auto start = std::chrono::steady_clock::now();
  auto stop = [] { return g_stop_requested.load(); };
  SimulationResult r;
  NetworkTally tally;
  LinkModel model;
  if (networked) {
    model = ParseLinkModel(net.model);
    const NetworkedResult nr = SimulateNetworked(s, d, g, model, {net.stale_after_s, net.control_lead}, writer, stop);
    r = nr.run;
    tally = nr.tally;
  } else {
    r = Simulate(s, d, g, writer, stop);
  }
  writer.Close();
  const RunStatus st = SimulateStatus(r, writer.error(), start);
  auto summary = BuildSummary(s, d, writer.metrics(), st);
  if (networked) summary["network"] = NetworkJson(model, net, tally);
  WriteJsonAtomic(dir + "/summary.json", summary);
  if (!quiet) {
    std::printf("%s", FormatSettlingTable(summary).c_str());
    if (networked) PrintNetwork(model, tally, writer.metrics());
    std::printf("wrote %s/trajectory.csv (%lld rows) and %s/summary.json in %.2f s\n", dir.c_str(), writer.rows(),
                dir.c_str(), st.wall_seconds);
  }
  return ExitOf(st);
}

}  // namespace ftc
