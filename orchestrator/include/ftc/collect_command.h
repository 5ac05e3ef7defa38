#pragma once
// `ftc collect RUN_DIR`: rebuilds trajectory.csv and summary.json of a distributed run from
// what its processes recorded (records/*.bin), with the collector `ftc run` itself uses. For a
// run whose orchestrator was killed, or that stopped on a full disk: the records survive a
// crash of any process (io/include/ftc/records.h), and this turns them into the usual results,
// marked partial when some period is missing.

#include <string>

namespace ftc {

/// Returns kExitOk when every period was recorded, kExitPartial when the results are partial.
/// Throws std::runtime_error (a missing or unreadable scenario.yaml or run.json) or
/// ScenarioError.
int RunCollect(const std::string& dir, bool quiet = false);

}  // namespace ftc
