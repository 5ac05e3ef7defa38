#pragma once
// `ftc run`, part 3 of 4 (plan, supervise, collect, report): the collector. Reads what every
// process recorded in a run directory (records/*.bin, and *.loop.json in real time) and merges
// it into trajectory.csv through the same writer and metrics as `ftc simulate`. It needs the
// run directory only, not the processes: tested on record files written by the test itself.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ftc/records.h"
#include "ftc/run_output.h"
#include "ftc/scenario.h"

namespace ftc {

/// Merges <dir>/records/{leader,follower-i}.bin (and plant.bin in real time, whose plant
/// states are the trajectory there) into `writer`. A missing or damaged record file is the
/// result's problem, naming the file, never an exception. The followers in `lost` (1..N: the
/// run went on without them) may have ended early, and the metrics judge the others only.
MergeResult CollectRecords(const Scenario& s, const std::string& dir, const std::string& mode, TrajectoryWriter& writer,
                           const std::vector<int>& lost = {});

/// The loop statistics of each named process (<dir>/records/NAME.loop.json), by name; a
/// process without a readable file is left out.
nlohmann::json ReadLoopStats(const std::string& dir, const std::vector<std::string>& names);

}  // namespace ftc
