#pragma once
#include <string>

#include "ftc/scenario.h"

namespace ftc {
/// `ftc simulate`: in-process run, writes trajectory.csv and summary.json. Returns the exit
/// code: 0 completed, 3 stopped early (divergence, signal) with partial results written.
int RunSimulate(const Scenario& s, const std::string& out_dir, bool quiet, std::string* used_dir = nullptr);
}  // namespace ftc
