#pragma once
// The controls' measured transit to the plant in a real-time run, against what the control
// lead allows. A control computed at period k for period k + D has (D + 0.35) h to reach the
// plant (realtime_step.h, kLeadMargin; docs/dds.md, "Delay"); `--control-lead auto` sizes D
// from the link model, which a real network does not have. The plant's loop.json gives each
// control input's transit (LoopStats::Transit: arrival - send stamp, on the two machines' wall
// clocks), so the report says whether D covered the delay the run met and which D would have.
// Pure: loop.json in, values, JSON and text out.

#include <nlohmann/json.hpp>
#include <string>

namespace ftc {

struct ControlDelay {
  bool measured = false;    ///< some control input of the plant has transit samples
  std::string input;        ///< the control input with the largest p99 transit
  double p99_ms = 0.0;      ///< its p99 [ms]
  double max_ms = 0.0;      ///< the largest transit of any control input [ms]
  long long samples = 0;    ///< transit samples over every control input
  int lead = 0;             ///< D the run used [periods]
  double period_ms = 0.0;   ///< h [ms]
  double allowed_ms = 0.0;  ///< (D + kLeadMargin) h [ms]: the delay D covers
  int lead_for_p99 = 0;     ///< the smallest D whose allowance exceeds p99_ms, at most kMaxControlLead
  [[nodiscard]] bool Covered() const { return p99_ms < allowed_ms; }
  /// Whether lead_for_p99 covers p99_ms (AutoControlLead gives its cap when no lead does).
  [[nodiscard]] bool Coverable() const;
};

/// From the plant's loop.json (its "inputs", each with "transit_us"), the run's lead D and its
/// period h [s].
ControlDelay MeasureControlDelay(const nlohmann::json& plant_loop, int lead, double h);
/// summary.json's "control_delay" (docs/outputs.md).
nlohmann::json ControlDelayJson(const ControlDelay& d);
/// The report's line, empty when nothing was measured.
std::string ControlDelayLine(const ControlDelay& d);

}  // namespace ftc
