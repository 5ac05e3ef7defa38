#pragma once
// The one translator between IDL types (ftc_msgs) and core types, in the spirit of Drake's
// acrobot_lcm: every message a process sends or receives passes through here, and every
// received sample is checked (agent id, finite numbers) before the core sees it.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ftc/agent.h"
#include "ftc/graph.h"
#include "ftc/observer.h"
#include "ftc/scenario.h"
#include "ftc_msgs.h"

namespace ftc::bus {

/// Checks finiteness only, of every entry of a d-vector.
inline constexpr PlausibleLimits kAnyFinite{std::numeric_limits<double>::infinity(),
                                            std::numeric_limits<double>::infinity(), kMaxDimension};

/// Messages carry d-vectors (idl/ftc_msgs.idl): entry a is axis a (0-based, a < d); the entries
/// from d on are sent as 0. `values` holds d entries, one per axis. The single-value forms are
/// the scalar case, d = 1.
ftc_msgs::Estimate ToMsg(int agent, long long step, const LeaderEstimate* values, int d, long long stamp_ns);
ftc_msgs::LeaderState ToLeaderMsg(long long step, const PlantState* values, int d, long long stamp_ns);
ftc_msgs::PlantState ToMsg(int agent, long long step, const PlantState* values, int d, long long stamp_ns);
ftc_msgs::Control ToControlMsg(int agent, long long step, const double* u, int d, long long stamp_ns);
inline ftc_msgs::Estimate ToMsg(int agent, long long step, const LeaderEstimate& e, long long stamp_ns) {
  return ToMsg(agent, step, &e, 1, stamp_ns);
}
inline ftc_msgs::LeaderState ToLeaderMsg(long long step, const PlantState& p, long long stamp_ns) {
  return ToLeaderMsg(step, &p, 1, stamp_ns);
}
inline ftc_msgs::PlantState ToMsg(int agent, long long step, const PlantState& p, long long stamp_ns) {
  return ToMsg(agent, step, &p, 1, stamp_ns);
}
inline ftc_msgs::Control ToControlMsg(int agent, long long step, double u, long long stamp_ns) {
  return ToControlMsg(agent, step, &u, 1, stamp_ns);
}

/// The value of axis `a` (0-based) of a received sample.
LeaderEstimate FromMsg(const ftc_msgs::Estimate& m, int a = 0);
PlantState FromMsg(const ftc_msgs::LeaderState& m, int a = 0);
PlantState FromMsg(const ftc_msgs::PlantState& m, int a = 0);
inline double FromMsg(const ftc_msgs::Control& m, int a = 0) {
  return m.u()[static_cast<std::size_t>(a)];
}

/// Whether a received sample may be used: it comes from (or is for) `expected_agent`, is of a
/// period >= 0 and its values are finite. Allocation-free, for the real-time path; Check says
/// why not. The leader's agent is 0.
/// `limits` (from the scenario, PlausibleMagnitudes) bounds every value: a finite 1e300 is no
/// state; an entry at or beyond the run's dimension (limits.axes) must be exactly 0. The
/// default (infinite, every axis) checks finiteness only.
bool Plausible(const ftc_msgs::Estimate& m, int expected_agent, const PlausibleLimits& limits = kAnyFinite);
bool Plausible(const ftc_msgs::LeaderState& m, int expected_agent = 0, const PlausibleLimits& limits = kAnyFinite);
bool Plausible(const ftc_msgs::PlantState& m, int expected_agent, const PlausibleLimits& limits = kAnyFinite);
bool Plausible(const ftc_msgs::Control& m, int expected_agent, const PlausibleLimits& limits = kAnyFinite);

/// Checks a received sample; the message names the topic, the sender and what is wrong
/// (a value by its name, with the axis when the run has more than one: "xhat_2").
std::optional<std::string> Check(const ftc_msgs::Estimate& m, int expected_agent,
                                 const PlausibleLimits& limits = kAnyFinite);
std::optional<std::string> Check(const ftc_msgs::LeaderState& m, int expected_agent = 0,
                                 const PlausibleLimits& limits = kAnyFinite);
std::optional<std::string> Check(const ftc_msgs::PlantState& m, int expected_agent,
                                 const PlausibleLimits& limits = kAnyFinite);
std::optional<std::string> Check(const ftc_msgs::Control& m, int expected_agent,
                                 const PlausibleLimits& limits = kAnyFinite);

/// Why a received sample is refused, or nothing: Plausible first, which allocates nothing, and
/// Check's words only for a sample it refuses (a lock-step period checks every input, and
/// building the topic's name for each one was per-sample work that grows with N).
template <typename T>
std::optional<std::string> Rejection(const T& m, int expected_agent, const PlausibleLimits& limits) {
  if (Plausible(m, expected_agent, limits)) return std::nullopt;
  return Check(m, expected_agent, limits);
}

/// Topic names: one topic per publishing agent, so each reader subscribes to exactly its
/// neighbours (docs/dds.md). Agent 0 is the leader.
std::string EstimateTopic(int agent);
std::string PlantTopic(int agent);
std::string ControlTopic(int agent);
inline constexpr const char* kLeaderTopic = "ftc/leader";
inline constexpr const char* kRunControlTopic = "ftc/run_control";
inline constexpr const char* kStatusTopic = "ftc/status";

/// The topics one process of a run writes and reads, from the graph: what its DDS Security
/// permissions allow (docs/security.md) and nothing more. `agent`: 0 the leader, 1..N
/// follower i, N+1 the plant, -1 the orchestrator.
///   leader:     writes ftc/leader and its control; reads its plant state and run control.
///   follower i: writes its estimate and control; reads its neighbours' estimates (the
///               paper's N_i, Section 2.1), its plant state, ftc/leader when b_i > 0, and run
///               control.
///   plant:      writes every agent's plant state; reads every agent's control, run control.
///   every agent writes ftc/status; only the orchestrator writes run control and reads status.
struct TopicGrant {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};
TopicGrant GrantOf(const Graph& g, int agent);

/// Agent status codes of AgentStatus::state.
enum class AgentState : unsigned { kStarting = 0, kReady = 1, kRunning = 2, kDone = 3, kFailed = 4, kStopped = 5 };
const char* StateName(AgentState s);

enum class Command : unsigned { kStart = 1, kStop = 2 };

}  // namespace ftc::bus
