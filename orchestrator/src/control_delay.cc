#include "ftc/control_delay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ftc/realtime_step.h"  // kMaxControlLead

namespace ftc {

int ControlDelay::LeadForP99() const {
  return lead + static_cast<int>(std::ceil(late_p99_ms / period_ms));
}

ControlDelay MeasureControlDelay(const nlohmann::json& plant_loop, int lead, double h) {
  ControlDelay d;
  d.lead = lead;
  d.period_ms = h * 1e3;
  if (!plant_loop.contains("inputs")) return d;
  for (const auto& [name, in] : plant_loop["inputs"].items()) {
    if (in.contains("transit_us") && in["transit_us"].value("count", 0LL) > 0)
      d.transit_p99_ms = std::max(d.transit_p99_ms, in["transit_us"]["p99"].get<double>() * 1e-3);
    if (!in.contains("lateness_us") || in["lateness_us"].value("count", 0LL) <= 0) continue;
    const auto& late = in["lateness_us"];
    d.samples += late["count"].get<long long>();
    const double p99_ms = late["p99"].get<double>() * 1e-3;
    const double max_ms = late["max"].get<double>() * 1e-3;
    d.late_max_ms = d.measured ? std::max(d.late_max_ms, max_ms) : max_ms;
    if (!d.measured || p99_ms > d.late_p99_ms) {
      d.late_p99_ms = p99_ms;
      d.input = name;
    }
    d.measured = true;
  }
  return d;
}

nlohmann::json ControlDelayJson(const ControlDelay& d) {
  return {{"input", d.input},
          {"lateness_p99_ms", d.late_p99_ms},
          {"lateness_max_ms", d.late_max_ms},
          {"transit_p99_ms", d.transit_p99_ms},
          {"samples", d.samples},
          {"control_lead", d.lead},
          {"covered", d.Covered()},
          {"control_lead_for_p99", std::clamp(d.LeadForP99(), 0, realtime::kMaxControlLead)},
          {"coverable", d.LeadForP99() <= realtime::kMaxControlLead}};
}

std::string ControlDelayLine(const ControlDelay& d) {
  if (!d.measured) return "";
  const int want = d.LeadForP99();
  std::string verdict = "--control-lead " + std::to_string(d.lead);
  if (d.Covered())
    verdict += " covered it";
  else if (want <= realtime::kMaxControlLead)
    verdict += " did NOT cover it; --control-lead " + std::to_string(want) + " would";
  else
    verdict += " did NOT cover it, and no lead up to " + std::to_string(realtime::kMaxControlLead) +
               " would (lower the --rate)";
  char line[512];
  std::snprintf(line, sizeof line,
                "control delay: at p99 the controls reached the plant %.2f ms %s they were due (%s; worst %.2f ms "
                "late; transit p99 %.2f ms): %s\n",
                std::fabs(d.late_p99_ms), d.Covered() ? "before" : "after", d.input.c_str(), d.late_max_ms,
                d.transit_p99_ms, verdict.c_str());
  return line;
}

}  // namespace ftc
