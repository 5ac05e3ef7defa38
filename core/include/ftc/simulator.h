#pragma once
// In-process simulator: the leader, every follower and the plant in one loop, running the same
// per-agent step functions (agent.h) as the distributed processes. Deterministic.
//
// Period k: every follower steps from period-k values (Jacobi across agents), then the plant
// advances every agent over the period. Record k holds the state at t_k and u^k.

#include <functional>
#include <string>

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

}  // namespace ftc
