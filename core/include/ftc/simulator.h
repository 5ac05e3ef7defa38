#pragma once
// In-process simulator: the leader, every follower and the plant in one loop, running the same
// per-agent step functions (agent.h) as the distributed processes. Deterministic.
//
// Period k: every follower steps from period-k values (Jacobi across agents), then the plant
// advances every agent over the period. Record k holds the state at t_k and u^k.

#include <functional>
#include <string>
#include <vector>

#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/metrics.h"
#include "ftc/scenario.h"

namespace ftc {

/// Receives one record per period, in order, including the final state (k = Steps()).
class StepSink {
 public:
  virtual ~StepSink() = default;
  virtual void OnStep(const StepRecord& r) = 0;
};

struct SimulationResult {
  bool completed = false;
  std::string stop_reason;  ///< empty when completed
  long long periods = 0;    ///< records delivered
};

/// Runs the scenario. should_stop (may be empty) is polled every 1024 periods.
SimulationResult Simulate(const Scenario& s, const Design& d, const GraphModel& g, StepSink& sink,
                          const std::function<bool()>& should_stop = {});

/// Receives one record per axis per period (agents in R^d, docs/dimensions.md), axis 1 first.
class AxesSink {
 public:
  virtual ~AxesSink() = default;
  virtual void OnStep(const std::vector<StepRecord>& axes) = 0;
};

/// Agents in R^d: the laws act on each axis alone (componentwise), so axis a is the scalar
/// problem AxisScenario(s, a), with its own design (its u0max and delta_i). Every axis steps
/// period k before any advances; each axis's records equal Simulate(AxisScenario(s, a)) bit for
/// bit. A divergence on any axis stops the run, naming the axis.
SimulationResult SimulateAxes(const Scenario& s, const std::vector<Design>& designs, const GraphModel& g,
                              AxesSink& sink, const std::function<bool()>& should_stop = {});

/// One design per axis: ComputeDesign(AxisScenario(s, a), g).
std::vector<Design> ComputeAxisDesigns(const Scenario& s, const GraphModel& g);

}  // namespace ftc
