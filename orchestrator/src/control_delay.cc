#include "ftc/control_delay.h"

#include <cstdio>

#include "ftc/realtime_step.h"  // kLeadMargin, AutoControlLead

namespace ftc {

bool ControlDelay::Coverable() const {
  return (lead_for_p99 + realtime::kLeadMargin) * period_ms > p99_ms;
}

ControlDelay MeasureControlDelay(const nlohmann::json& plant_loop, int lead, double h) {
  ControlDelay d;
  d.lead = lead;
  d.period_ms = h * 1e3;
  d.allowed_ms = (lead + realtime::kLeadMargin) * d.period_ms;
  if (!plant_loop.contains("inputs")) return d;
  for (const auto& [name, in] : plant_loop["inputs"].items()) {
    if (!in.contains("transit_us")) continue;
    const auto& t = in["transit_us"];
    const long long count = t.value("count", 0LL);
    if (count <= 0) continue;
    d.samples += count;
    const double p99_ms = t["p99"].get<double>() * 1e-3;
    d.max_ms = d.measured ? std::max(d.max_ms, t["max"].get<double>() * 1e-3) : t["max"].get<double>() * 1e-3;
    if (!d.measured || p99_ms > d.p99_ms) {
      d.p99_ms = p99_ms;
      d.input = name;
    }
    d.measured = true;
  }
  if (d.measured) d.lead_for_p99 = realtime::AutoControlLead(d.p99_ms * 1e-3, h);
  return d;
}

nlohmann::json ControlDelayJson(const ControlDelay& d) {
  return {{"input", d.input},           {"transit_p99_ms", d.p99_ms},
          {"transit_max_ms", d.max_ms}, {"samples", d.samples},
          {"control_lead", d.lead},     {"allowed_ms", d.allowed_ms},
          {"covered", d.Covered()},     {"control_lead_for_p99", d.lead_for_p99}};
}

std::string ControlDelayLine(const ControlDelay& d) {
  if (!d.measured) return "";
  std::string verdict = "covered";
  if (!d.Covered()) {
    verdict = d.Coverable() ? "NOT covered, --control-lead " + std::to_string(d.lead_for_p99) + " would be"
                            : "NOT covered, and no lead up to " + std::to_string(realtime::kMaxControlLead) +
                                  " covers it (lower the --rate)";
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "control delay: controls reached the plant in %.2f ms at p99 (%s; max %.2f ms, on the senders' and "
                "the plant's wall clocks); --control-lead %d allows %.2f ms: %s\n",
                d.p99_ms, d.input.c_str(), d.max_ms, d.lead, d.allowed_ms, verdict.c_str());
  return line;
}

}  // namespace ftc
