#pragma once
// `ftc run`, part 3 of 4 (plan, supervise, collect, report): the collector. Reads what every
// process recorded in a run directory (records/*.bin, and *.loop.json in real time) and merges
// it into trajectory.csv through the same writer and metrics as `ftc simulate`. It needs the
// run directory only, not the processes: tested on record files written by the test itself.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ftc/axes_output.h"
#include "ftc/modes.h"
#include "ftc/records.h"
#include "ftc/run_output.h"
#include "ftc/scenario.h"

namespace ftc {

/// Merges <dir>/records/{leader,follower-i}.bin (and plant.bin in real time, whose plant
/// states are the trajectory there) into `writer`. A missing or damaged record file is the
/// result's problem, naming the file, never an exception. The followers in `lost` (1..N: the
/// run went on without them) may have ended early, and the metrics judge the others only.
MergeResult CollectRecords(const Scenario& s, const std::string& dir, Mode mode, TrajectoryWriter& writer,
                           const std::vector<int>& lost = {});
/// The same for a run in R^d (s.dimension() > 1, docs/dimensions.md): every axis's records into
/// the writer `ftc simulate` uses for such a run; a follower in `lost` is absent (nan) from
/// its first missing period on, on every axis.
MergeResult CollectAxesRecords(const Scenario& s, const std::string& dir, Mode mode, AxesTrajectoryWriter& writer,
                               const std::vector<int>& lost = {});

/// A run's records merged into trajectory.csv, on a line or in R^d alike: what `ftc run` and
/// `ftc collect` report from.
struct CollectedRun {
  MergeResult merged;
  std::string write_error;  ///< the trajectory file's first write error; empty when every row was written
  /// summary.json for the run's status: BuildSummary, or BuildAxesSummary in R^d (the gains of
  /// each axis's design).
  std::function<nlohmann::json(const RunStatus&)> summary;
};
/// Merges the records of the run in `dir` into `csv` (CollectRecords or CollectAxesRecords).
/// Throws std::runtime_error naming `csv` when it cannot be created.
CollectedRun CollectRun(const Scenario& s, const std::string& dir, Mode mode, const std::string& csv,
                        const std::vector<int>& lost = {});

/// The loop statistics of each named process (<dir>/records/NAME.loop.json), by name; a
/// process without a readable file is left out.
nlohmann::json ReadLoopStats(const std::string& dir, const std::vector<std::string>& names);

}  // namespace ftc
