#pragma once
// Every conflict between the options of `ftc run`, the scenario and the inventory, found in one
// place and reported in one pass: each message names both sides and why they cannot go
// together. `ftc run` throws them as one ScenarioError labelled "conflicting options" (exit 2)
// before it creates anything. What stays refused, and its physical reason, is the docs'
// table of refusals (docs/processes.md, "What ftc run refuses").

#include <string>
#include <vector>

#include "ftc/inventory.h"
#include "ftc/run_command.h"
#include "ftc/scenario.h"

namespace ftc {

/// `given`: the options as typed; `o`: resolved (transport, discovery, control lead). `inv`:
/// the inventory, or nullptr. Empty when everything fits.
std::vector<std::string> RunConflicts(const RunOptions& given, const RunOptions& o, const Scenario& s,
                                      const Inventory* inv);

}  // namespace ftc
