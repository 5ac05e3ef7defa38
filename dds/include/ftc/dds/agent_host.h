#pragma once
// An agent host: several agents in one process, on one shared participant (ROS 2's component
// container, for ftc's agents). Each agent keeps its own node: its own status writer, its own
// readers and writers of the same topics as when it has a process of its own, its own record
// and its own failure reports, so a rejected sample or a divergence names the agent. Samples
// between agents of one host are delivered inside the process (Fast DDS's intra-process
// delivery), without the transport. docs/processes.md, "Agent hosts".

#include <string>
#include <vector>

#include "ftc/dds/node.h"
#include "ftc/scenario.h"

namespace ftc::bus {

/// The agents of an `ftc-agents --agents LIST`: comma-separated items, each "leader" (agent 0),
/// "plant" (agent N+1), a follower index i in 1..n or a range "i-j" of them. Returned sorted,
/// leader first, plant last. Throws std::invalid_argument naming the item that is wrong (not a
/// follower of N = n, a range backwards, an agent twice, an empty list).
std::vector<int> ParseAgentList(const std::string& text, int n);

/// The list form of `agents` (ParseAgentList reads it back): "leader,1-4,7,plant".
std::string FormatAgentList(const std::vector<int>& agents, int n);

/// The name of a host of `agents` (its participant's, its log's): "agents-" and the list with
/// '+' for ',': "agents-1-25", "agents-leader+3+7".
std::string HostName(const std::vector<int>& agents, int n);

/// Runs `agents` of scenario `s` in this process, each on its own thread, on one participant.
/// Returns the process's exit code: kExitFailed if any agent failed, else kExitStopped if any
/// was stopped, else kExitDone (node.h). An agent that throws reports FAILED with the reason,
/// and the others carry on until the orchestrator stops them.
int RunAgentHost(const NodeOptions& o, const Scenario& s, const std::vector<int>& agents);

}  // namespace ftc::bus
