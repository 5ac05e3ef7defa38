#pragma once
// Batched simulation: B independent closed loops of one scenario (same graph, gains, protocol
// and scheme; each its own initial conditions and disturbance amplitudes and phases), stepped
// together in structure-of-arrays form and vectorised over the batch. It is `ftc verify`'s
// engine (docs/verify.md).
//
// Every lane runs exactly the period of the in-process simulator (simulator.h, agent.h): the
// observer of Section 4.1 / eq. (45), the controller of Theorem 4 / eq. (47), the plant's
// forward-Euler sub-steps, the same operations in the same order. A lane therefore equals
// `Simulate` on the scenario that lane describes (LaneScenario) bit for bit; the batch engine's
// tests check it for both schemes and both protocols.
//
// Nothing per period is stored: the settling meters of metrics.h run in-stream for every lane.
//
// Disturbances: a follower's sine (or cosine) Delta_i(t) = off + A sin(th) + Q cos(th),
// th = omega t + phi, is shared by every lane up to (A, Q): a lane's amplitude R and phase
// shift psi give A = R cos psi, Q = R sin psi, so sin/cos(th) are evaluated once per period for
// the whole batch. A constant disturbance takes a per-lane value; a piecewise one is shared.

#include <atomic>
#include <optional>
#include <vector>

#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/scenario.h"

namespace ftc {

/// One closed loop's start and disturbance.
struct LaneStart {
  double leader_x = 0.0;                 ///< x0(0), m
  double leader_v = 0.0;                 ///< v0(0), m/s
  std::vector<double> x, v, xhat, vhat;  ///< per follower (index i-1)
  /// Per follower: sine/cosine: the in-phase amplitude A and the quadrature amplitude Q;
  /// constant: the value in `amplitude` (Q unused); piecewise: unused (shared).
  std::vector<double> amplitude, quadrature;
};

/// The scenario's own start: a lane that equals `Simulate(s, ...)`.
LaneStart ScenarioLane(const Scenario& s);

/// The scenario a lane describes (for `ftc simulate`): s with the lane's start and disturbances.
Scenario LaneScenario(const Scenario& s, const LaneStart& lane);

/// The three settling times of one lane, in-stream (metrics.h semantics: (k_last + 1) h,
/// empty when the error still exceeds the tolerance at the last period).
struct LaneResult {
  std::optional<double> observer_velocity;
  std::optional<double> observer_position;
  std::optional<double> tracking;
  /// First period whose record is non-finite or beyond kDivergenceLimit (FindDivergence);
  /// -1 when the lane stayed sane. A diverged lane has no settling times.
  long long diverged_period = -1;
  /// The state at the horizon (what Simulate's last record holds); unspecified for a lane that
  /// diverged. Amplitudes are the lane's own.
  LaneStart end;
};

struct BatchOptions {
  int threads = 1;  ///< worker threads (>= 1); lanes are split in blocks, results do not depend on it
  /// Polled every 1024 periods of every block (may be null): when it reads true the run ends
  /// early and the results are not to be used (the caller reports the stop).
  const std::atomic<bool>* stop = nullptr;
};

/// Runs every lane over the scenario's horizon with its scheme, period and sub-steps.
/// Pure: the result of lane l depends only on (s, d, g, lanes[l]). A single lane runs on
/// Simulate itself (faster than a block holding one lane; the same bits).
std::vector<LaneResult> SimulateBatch(const Scenario& s, const Design& d, const GraphModel& g,
                                      const std::vector<LaneStart>& lanes, const BatchOptions& options = {});

}  // namespace ftc
