#pragma once
// Whether the controls of a real-time run reached the plant in time, and which control lead
// would have made them. A control of period m is due at the end of the plant's window of period
// m + 1, t_{m+1} + 0.2 h (realtime_step.h, kPlantWindow), which integrates [t_m, t_{m+1}] under
// it; the plant times each control's arrival against that instant on its own clock
// (LoopStats::Lateness, loop.json "lateness_us"). With a lead D a follower computes that control
// at period m - D (docs/dds.md, "Control lead"), so j more periods of lead make it j h earlier:
// the lead that covers a p99 lateness L is D + ceil(L / h). `--control-lead auto` sizes D from
// the link model, which a real network does not have; this says what the run met.
// Pure: loop.json in, values, JSON and text out.

#include <nlohmann/json.hpp>
#include <string>

namespace ftc {

struct ControlDelay {
  bool measured = false;        ///< some control input of the plant has lateness samples
  std::string input;            ///< the control input with the largest p99 lateness
  double late_p99_ms = 0.0;     ///< its p99 lateness [ms] (negative: that much early)
  double late_max_ms = 0.0;     ///< the largest lateness of any control [ms]
  double transit_p99_ms = 0.0;  ///< the largest p99 transit of a control (send to arrival, two wall clocks) [ms]
  long long samples = 0;        ///< lateness samples over every control input
  int lead = 0;                 ///< D the run used [periods]
  double period_ms = 0.0;       ///< h [ms]
  [[nodiscard]] bool Covered() const { return late_p99_ms <= 0.0; }
  /// D + ceil(late_p99 / h), the smallest lead whose controls arrive by their instant at p99
  /// (below D when they were early by whole periods); not clamped.
  [[nodiscard]] int LeadForP99() const;
};

/// From the plant's loop.json (its "inputs", each with "lateness_us" and "transit_us"), the
/// run's lead D and its period h [s].
ControlDelay MeasureControlDelay(const nlohmann::json& plant_loop, int lead, double h);
/// summary.json's "control_delay" (docs/outputs.md).
nlohmann::json ControlDelayJson(const ControlDelay& d);
/// The report's line, empty when nothing was measured.
std::string ControlDelayLine(const ControlDelay& d);

}  // namespace ftc
