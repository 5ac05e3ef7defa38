#pragma once
// `ftc simulate --network MODEL`: what a network (LinkModel: loss, delay +- jitter) does to a
// real-time run, predicted in one process. It runs the real-time schedule of `ftc run --mode
// realtime` (core/realtime_step.h) as discrete events with zero compute time: every process
// wakes at its phase, waits for its inputs of the period until its window ends, takes the
// newest sample of each that has arrived, and sends at that instant; every sample on every
// link (sender -> receiver) is lost or delayed by its own draw of the model. A follower's
// period is RealtimeFollowerStep, the step the real-time processes run; the leader carries a
// late plant sample with AdvanceLeader; the plant integrates each agent under the newest
// control it holds (u = 0 when it is missing). Deterministic for a seed.
//
// With an ideal model (no loss, no delay) every sample is on time and this is `Simulate` with
// period h, bit for bit (NetworkedSimulator.IdealNetworkIsTheSampledDataSimulation).
//
// Not modelled: compute time, OS scheduling and clock offsets; a neighbour's estimate of
// period k+1 that arrives while a follower still waits for period k ends its wait in the
// processes, and here only if the neighbour ran earlier in the period (followers are taken in
// index order, the order of their phases).

#include <functional>

#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/link_model.h"
#include "ftc/metrics.h"
#include "ftc/scenario.h"
#include "ftc/simulator.h"

namespace ftc {

/// Counts of what the network did, summed over every link.
struct NetworkTally {
  long long sent = 0;  ///< samples sent, per link
  long long lost = 0;  ///< of them lost
  /// Of them dropped on arrival because a later sample of the same link arrived first: a
  /// best-effort DDS reader never delivers a writer's older sample after a newer one (DDS 1.4,
  /// 2.2.3.14, RELIABILITY BEST_EFFORT; Fast DDS drops it), so a jitter beyond the spacing of a
  /// link's samples costs samples as a loss does.
  long long overtaken = 0;
  long long late = 0;     ///< inputs a period used from an earlier period (carried to t_k)
  long long missing = 0;  ///< inputs a period had none of, or only older than stale_after_s
  /// Follower-periods cut off from the leader: no usable leader sample and no usable neighbour
  /// estimate (FollowerPeriod::heard), where a real-time follower logs "cut off".
  long long cut_off = 0;
};

struct NetworkedResult {
  SimulationResult run;
  NetworkTally tally;
};

/// ftc run's real-time options that shape the schedule.
struct RealtimeOptions {
  double stale_after_s = 0.05;  ///< --stale-after
  int control_lead = 0;         ///< --control-lead D: controls computed D periods ahead (realtime_step.h)
};

/// Runs the scenario's real-time schedule at period h = s.Period() over `net`. Records go to
/// `sink` as in `Simulate`, with the plant's true states and the controls it applied.
NetworkedResult SimulateNetworked(const Scenario& s, const Design& d, const GraphModel& g, const LinkModel& net,
                                  const RealtimeOptions& o, StepSink& sink,
                                  const std::function<bool()>& should_stop = {});

/// The same in R^d (dimension > 1, docs/dimensions.md): axis a is the scalar problem
/// AxisScenario(s, a) with designs[a], all over the one network. A link's draws depend on the
/// link, the kind of sample and its period, never on the values (StreamOf), so every axis sees
/// the same losses and delays: one sample that carries every axis, as the processes send it.
/// Axes 1..d-1 are held in memory while the last one runs (a prediction has the loop's
/// periods, 1/rate, not dt's). The tally is the run's (every axis has the same).
NetworkedResult SimulateNetworkedAxes(const Scenario& s, const std::vector<Design>& designs, const GraphModel& g,
                                      const LinkModel& net, const RealtimeOptions& o, AxesSink& sink,
                                      const std::function<bool()>& should_stop = {});

}  // namespace ftc
