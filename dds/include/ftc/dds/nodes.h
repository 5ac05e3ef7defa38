#pragma once
// The three agent nodes. Each owns its NodeRuntime (bus, status) and its topics, and runs the
// core's per-agent step (ftc/agent.h) in lock-step or in a real-time loop.
//
//   leader   (agent 0):   reads plant/0; publishes leader (to followers with b_i > 0) and control/0
//   follower (agent i):   reads plant/i, est/j for its neighbours j (those it hears), leader if b_i > 0;
//                         publishes est/i (to the followers that hear it) and control/i (to the plant)
//   plant    (agent N+1): reads control/0..N; publishes plant/0..N

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ftc/agent.h"
#include "ftc/dds/node.h"
#include "ftc/design.h"
#include "ftc/loop_stats.h"
#include "ftc/records.h"
#include "ftc/scenario.h"

namespace ftc::bus {

/// Lock-step: the plant advances no agent more than this many periods ahead of the slowest,
/// which bounds every queue (KEEP_LAST 32) and how far the leader may lead a follower.
constexpr long long kLockstepWindow = 8;

/// One value per axis of a run in R^d (docs/dimensions.md): entries 0..d-1 are used.
template <typename T>
using PerAxis = std::array<T, kMaxDimension>;

/// The scalar problem of each axis, AxisScenario(s, a) for a < d: a node runs the core's
/// per-agent step once per axis, each with its axis's leader, followers and design (the laws
/// act componentwise, so each axis is the paper's problem; docs/dimensions.md).
std::vector<Scenario> AxisScenarios(const Scenario& s);

/// Axis a's block of a follower's record (records.h): x_i, v_i (the plant sample used),
/// xhat_i, vhat_i, u_i.
inline void FollowerFieldsOf(double* rec, int a, const PlantState& plant, const LeaderEstimate& own, double u) {
  double* block = rec + static_cast<std::ptrdiff_t>(kFollowerFields) * a;
  block[0] = plant.x;
  block[1] = plant.v;
  block[2] = own.xhat;
  block[3] = own.vhat;
  block[4] = u;
}
/// Axis a's block of the leader's record (records.h): x0, v0, u0.
inline void LeaderFieldsOf(double* rec, int a, const PlantState& x0, double u0) {
  double* block = rec + static_cast<std::ptrdiff_t>(kLeaderFields) * a;
  block[0] = x0.x;
  block[1] = x0.v;
  block[2] = u0;
}

/// Waits for START (after READY); returns the exit code when the process must end instead
/// (STOP or a signal came first); nothing when the run starts (t0_ns then holds its start time).
inline std::optional<int> AwaitStart(NodeRuntime& rt, std::int64_t* t0_ns) {
  if (!rt.WaitStart(t0_ns)) {
    rt.Report(AgentState::kStopped, -1, "stopped before start");
    return kExitStopped;
  }
  return std::nullopt;
}

/// The start every agent shares: wait until each expectation holds (reporting READY), then for
/// START. Returns the exit code when the process must end instead (discovery failed, or STOP or
/// a signal came before START); nothing when the run starts (t0_ns then holds its start time).
inline std::optional<int> MatchAndStart(NodeRuntime& rt, const std::vector<Expectation>& e, std::int64_t* t0_ns) {
  if (!rt.WaitMatched(e)) return kExitFailed;
  return AwaitStart(rt, t0_ns);
}

class FollowerNode {
 public:
  /// `shared`: an agent host's bus (node.h SharedBus); nullptr: a participant of its own.
  FollowerNode(const NodeOptions& o, const Scenario& s, int index, const SharedBus* shared = nullptr);
  ~FollowerNode();
  int Run();
  NodeRuntime& runtime() { return *rt_; }  ///< its status reports (an agent host reports its failures)

  /// Run() in parts, for an agent host that steps several followers on one thread in real time
  /// (agent_host.h): each returns the exit code when the follower has ended, nothing otherwise.
  /// Match: every peer matched, READY reported. AwaitStart: START came.
  std::optional<int> Match();
  std::optional<int> AwaitStart();
  /// Real time: period -1 (sleeps until its deadline and sends the initial estimate), then
  /// periods 0..Steps() in order (each sleeps until its deadline, then runs), then the end.
  /// RunRealtime is exactly these calls. RealtimeEnd reports DONE and waits up to `linger_s`
  /// for STOP (a host that ends several followers lingers once, after every DONE).
  void RealtimeBegin();
  std::optional<int> RealtimePeriod(long long k);
  /// RealtimePeriod in parts, for a host that serves whichever of its followers is ready: its
  /// deadline (it wakes then) and the end of its input window in period k; whether every input
  /// of period k is there (under the bus lock, read only: a WaitUntil predicate); and the rest
  /// of the period, `late_us` after its deadline, having waited `wait_us` for its inputs.
  [[nodiscard]] std::chrono::steady_clock::time_point RealtimeDeadline(long long k) const;
  [[nodiscard]] std::chrono::steady_clock::time_point RealtimeWindowEnd(long long k) const;
  [[nodiscard]] bool RealtimeInputsFresh(long long k) const;
  std::optional<int> RealtimeStep(long long k, double late_us, double wait_us);
  int RealtimeEnd(double linger_s = 10.0);
  [[nodiscard]] double Phase() const;  ///< its wake-up in a period, as a fraction of h (realtime_step.h)

 private:
  int RunLockstep();
  int RunRealtime();
  struct Realtime;  ///< the real-time loop's state (realtime_nodes.cc)
  // RealtimeStep's parts, in order, over rt_loop_ (realtime_nodes.cc):
  void RealtimeCompute(long long k);               ///< take the inputs, run RealtimeFollowerStep per axis
  void ReportReach(long long k);                   ///< log when the follower is cut off or hears again
  std::optional<int> RealtimeRecord(long long k);  ///< record the period; an exit code on failure
  void RealtimeSend(long long k);                  ///< the control u(k + D), then the estimate of k + 1
  std::shared_ptr<Realtime> rt_loop_;              ///< shared_ptr: its type is complete in realtime_nodes.cc only
  /// One lock-step period if every input of it is there (LockstepDriver's step).
  bool StepLockstep();
  bool LockstepReady(long long k) const;           ///< under the bus lock
  std::string LockstepMissing(long long k) const;  ///< under the bus lock
  /// The lock-step state carried from one period to the next (touched only by StepLockstep).
  struct LockstepState {
    PerAxis<LeaderEstimate> own;
    std::vector<NeighbourEstimate> nb;
    std::vector<ftc_msgs::Estimate> est;
    ftc_msgs::PlantState plant;
    ftc_msgs::LeaderState leader;
  };
  Scenario scenario_;
  std::vector<Scenario> axes_ = AxisScenarios(scenario_);    ///< one scalar problem per axis
  int d_ = scenario_.dimension();                            ///< axes
  PlausibleLimits limits_ = PlausibleMagnitudes(scenario_);  ///< received values beyond are refused
  std::int64_t t0_ns_ = 0;                                   ///< common start time (wall clock) announced with START
  /// Its configuration per phase of the graph's schedule (one without), per axis: axis a's
  /// gains are its own design's (its u0max and delta_i); the links are the same on every axis.
  std::vector<FollowerPlan> plans_;
  const FollowerPlan& links() const { return plans_.front(); }  ///< the neighbours and leader link of every axis
  /// (xhat_i, vhat_i)(0) on every axis: the scenario's initial estimates.
  PerAxis<LeaderEstimate> InitialEstimates() const;
  int index_ = 0;      ///< i, 1..N
  int listeners_ = 0;  ///< followers that hear this one: the readers of its estimate topic
  std::unique_ptr<NodeRuntime> rt_;
  std::unique_ptr<Writer<ftc_msgs::Estimate>> est_out_;
  std::unique_ptr<Writer<ftc_msgs::Control>> control_out_;
  std::vector<std::unique_ptr<Reader<ftc_msgs::Estimate>>>
      est_in_;  ///< plan_.Union() order: the neighbours over the schedule
  std::unique_ptr<Reader<ftc_msgs::PlantState>> plant_in_;
  std::unique_ptr<Reader<ftc_msgs::LeaderState>> leader_in_;  ///< only if b_i > 0
  std::unique_ptr<RecordWriter> record_;
  LockstepState ls_;
  std::unique_ptr<LockstepDriver> lockstep_;  ///< outlives every listener call (Shutdown in the destructor)
};

class LeaderNode {
 public:
  LeaderNode(const NodeOptions& o, const Scenario& s, const SharedBus* shared = nullptr);
  ~LeaderNode();
  int Run();
  NodeRuntime& runtime() { return *rt_; }  ///< its status reports (an agent host reports its failures)

 private:
  int RunLockstep();
  int RunRealtime();
  bool StepLockstep();  ///< LockstepDriver's step
  Scenario scenario_;
  std::vector<Scenario> axes_ = AxisScenarios(scenario_);    ///< one scalar problem per axis
  int d_ = scenario_.dimension();                            ///< axes
  PlausibleLimits limits_ = PlausibleMagnitudes(scenario_);  ///< received values beyond are refused
  std::int64_t t0_ns_ = 0;                                   ///< common start time (wall clock) announced with START
  int linked_followers_ = 0;
  std::unique_ptr<NodeRuntime> rt_;
  std::unique_ptr<Writer<ftc_msgs::LeaderState>> leader_out_;
  std::unique_ptr<Writer<ftc_msgs::Control>> control_out_;
  std::unique_ptr<Reader<ftc_msgs::PlantState>> plant_in_;
  std::unique_ptr<RecordWriter> record_;
  std::unique_ptr<LockstepDriver> lockstep_;  ///< outlives every listener call (Shutdown in the destructor)
};

class PlantNode {
 public:
  PlantNode(const NodeOptions& o, const Scenario& s, const SharedBus* shared = nullptr);
  ~PlantNode();
  int Run();
  NodeRuntime& runtime() { return *rt_; }  ///< its status reports (an agent host reports its failures)

 private:
  int RunLockstep();
  int RunRealtime();
  bool StepLockstep();  ///< LockstepDriver's step
  bool PublishState(std::size_t a, std::string* why);
  /// The lock-step state (touched only by StepLockstep, and by RunLockstep before it starts).
  struct LockstepState {
    std::vector<PerAxis<PlantState>> state;  ///< index = agent
    std::vector<long long> next;             ///< period whose control agent a must send next
    std::vector<ftc_msgs::Control> u;
    std::vector<bool> got;
    long long slowest = 0;             ///< min of next
    std::size_t at_slowest = 0;        ///< agents whose next is `slowest`
    bool rescan = true;                ///< look at every agent (at start, and when `slowest` moved)
    std::vector<std::size_t> look_at;  ///< the agents this step looks at, each once
    std::vector<char> looking;         ///< index = agent: in look_at (while it is built)
    std::vector<std::size_t> again;    ///< advanced last step: a later control may be queued
  };
  /// Agents whose control arrived since the last step, noted by each control reader's arrival
  /// note (bus.h, under the bus mutex), so that a step looks at those only, not at all N + 1.
  /// Under the bus mutex; `agents` has room for every agent, so a note never allocates.
  struct Arrivals {
    std::vector<std::size_t> agents;
    std::vector<char> noted;  ///< index = agent: already in `agents`
  };
  Arrivals arrivals_;
  std::vector<std::function<void()>> control_notes_;  ///< index = agent: notes its arrival
  /// Moves the noted arrivals into ls_.look_at (with ls_.again, or every agent on a rescan).
  /// Under the bus lock.
  void TakeArrivals();
  /// Whether a step may advance an agent: a control arrived, or the last step left agents to
  /// look at again (LockstepDriver's `ready`; under the bus mutex).
  bool LockstepReady() const;
  /// Recomputes ls_.slowest and ls_.at_slowest (O(N): once per period, when the last agent
  /// of the slowest period advanced).
  void FindSlowest();
  /// Agent a's state of period k on every axis: axis j of its AxisScenario (a = 0 the leader).
  PerAxis<PlantState> InitialState(std::size_t a) const;
  /// Advances agent a over [t, t + h] under u[0..d-1], each axis with its disturbance.
  void Advance(PerAxis<PlantState>& x, std::size_t a, const ftc_msgs::Control& u, double t) const;
  Scenario scenario_;
  std::vector<Scenario> axes_ = AxisScenarios(scenario_);    ///< one scalar problem per axis
  int d_ = scenario_.dimension();                            ///< axes
  PlausibleLimits limits_ = PlausibleMagnitudes(scenario_);  ///< received values beyond are refused
  std::int64_t t0_ns_ = 0;                                   ///< common start time (wall clock) announced with START
  std::unique_ptr<NodeRuntime> rt_;
  std::vector<std::unique_ptr<Writer<ftc_msgs::PlantState>>> plant_out_;  ///< index = agent
  std::vector<std::unique_ptr<Reader<ftc_msgs::Control>>> control_in_;    ///< index = agent
  std::unique_ptr<RecordWriter> record_;                                  ///< real time: the true states every period
  LockstepState ls_;
  std::unique_ptr<LockstepDriver> lockstep_;  ///< outlives every listener call (Shutdown in the destructor)
};

}  // namespace ftc::bus
