#include "ftc/run_conflicts.h"

#include <algorithm>

#include "ftc/dds/node.h"  // ParseMute
#include "ftc/launch_plan.h"

namespace ftc {

namespace {

/// Options that need real time: lock-step has no wall clock to lead, mute or go on without.
void NeedRealTime(const RunOptions& given, const RunOptions& o, std::vector<std::string>& e) {
  if (o.mode == Mode::kRealtime) return;
  const std::string mode = "--mode " + EnumName(o.mode);
  if (given.control_lead_given.value_or(0) > 0)
    e.push_back("--control-lead " + std::to_string(*given.control_lead_given) + " with " + mode +
                ": lock-step has no network delay to lead (--mode realtime)");
  if (!o.mute_estimate.empty())
    e.push_back("--mute-estimate " + o.mute_estimate + " with " + mode +
                ": in lock-step the muted follower's neighbours would wait for its estimate until the stall timeout "
                "(--mode realtime)");
  if (o.on_agent_loss == AgentLossPolicy::kContinue)
    e.push_back("--on-agent-loss continue with " + mode +
                ": in lock-step every follower waits for its neighbours' samples of every period, so the run cannot "
                "go on without one (--mode realtime)");
}

/// Shared memory reaches the processes of one machine, and only with unicast discovery.
void SharedMemory(const RunOptions& o, std::vector<std::string>& e) {
  if (o.transport != Transport::kShm) return;
  if (!o.hosts.empty())
    e.push_back("--transport shm with --hosts " + o.hosts +
                ": shared memory reaches the processes of one machine only (--transport udp)");
  if (!o.network.empty())
    e.push_back("--transport shm with --network " + o.network +
                ": the link model drops and delays UDP datagrams, and shared memory would carry the data past it "
                "(--transport udp)");
  if (o.discovery == Discovery::kMulticast)
    e.push_back("--transport shm with --discovery multicast: shared memory needs discovery loopback or server");
}

bool AgentHosts(const RunOptions& o, const Inventory* inv) {
  if (o.agents_per_process > 1) return true;
  return inv != nullptr &&
         std::any_of(inv->hosts.begin(), inv->hosts.end(), [](const HostSpec& h) { return h.agents_per_process > 1; });
}

}  // namespace

std::vector<std::string> RunConflicts(const RunOptions& given, const RunOptions& o, const Scenario& s,
                                      const Inventory* inv) {
  std::vector<std::string> e;
  NeedRealTime(given, o, e);
  SharedMemory(o, e);
  if (AgentHosts(o, inv)) {
    const std::string k = o.agents_per_process > 1 ? "--agents-per-process " + std::to_string(o.agents_per_process)
                                                   : "the inventory's agents_per_process";
    if (o.on_agent_loss == AgentLossPolicy::kContinue)
      e.push_back(k +
                  " with --on-agent-loss continue: a lost follower's process runs others too; give each agent a "
                  "process of its own (--agents-per-process 1)");
    if (!SecureDir(o, inv).empty())
      e.push_back(k +
                  " with --secure: each agent authenticates with an identity of its own, and a host has one "
                  "participant");
  }
  if (const auto mute = bus::ParseMute(o.mute_estimate, true); mute && mute->agent > s.n())
    e.push_back("--mute-estimate " + o.mute_estimate + " with the scenario's N = " + std::to_string(s.n()) +
                ": follower " + std::to_string(mute->agent) + " is out of range");
  if (!o.hosts.empty() && given.discovery == Discovery::kServer)
    e.push_back("--discovery server with --hosts " + o.hosts + ": the inventory's dds.discovery chooses the discovery");
  const bool secure = !SecureDir(o, inv).empty();
  if (secure && inv != nullptr && inv->discovery == Discovery::kServer)
    e.push_back(
        "--secure with the inventory's discovery 'server': the discovery server has no identity (use "
        "discovery 'peers' or 'multicast')");
  return e;
}

}  // namespace ftc
