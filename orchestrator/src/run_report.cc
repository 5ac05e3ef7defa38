#include "ftc/run_report.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "ftc/control_delay.h"
#include "ftc/dds/node.h"
#include "ftc/run_output.h"

namespace ftc {

namespace {

std::string Format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string Format(const char* fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

/// The loop table: one row per process with loop statistics.
std::string LoopTable(const nlohmann::json& summary) {
  std::string out = Format("%-12s %10s %10s %10s %9s %11s %14s %8s %8s\n", "process", "jitter p50", "p99 [us]",
                           "max [us]", "overruns", "compute p99", "msg age p99", "late", "missing");
  for (const auto& p : summary["processes"]) {
    if (!p.contains("loop")) continue;
    const auto& l = p["loop"];
    double age = 0.0;
    long long stale = 0;
    long long missing = 0;
    for (const auto& [name, in] : l["inputs"].items()) {
      age = std::max(age, in["age_us"]["p99"].get<double>());
      stale += in["stale"].get<long long>();
      missing += in["missing"].get<long long>();
    }
    out += Format("%-12s %10.1f %10.1f %10.1f %9lld %11.1f %14.1f %8lld %8lld\n", p["name"].get<std::string>().c_str(),
                  l["jitter_us"]["p50"].get<double>(), l["jitter_us"]["p99"].get<double>(),
                  l["jitter_us"]["max"].get<double>(), l["deadline_overruns"].get<long long>(),
                  l["compute_us"]["p99"].get<double>(), age, stale, missing);
  }
  return out;
}

/// Scheduling: one line for the whole run, not one per process.
std::string SchedulingLine(const nlohmann::json& summary, bool asked) {
  int refused = 0;
  int processes = 0;
  for (const auto& p : summary["processes"]) {
    if (!p.contains("loop")) continue;
    ++processes;
    if (p["loop"].value("scheduling", std::string()) == "refused") ++refused;
  }
  if (refused > 0)
    return Format(
        "scheduling: SCHED_FIFO refused for %d of %d processes (needs root or CAP_SYS_NICE): they ran with normal "
        "scheduling, so expect larger jitter\n",
        refused, processes);
  if (asked)
    return Format(
        "scheduling: SCHED_FIFO for all %d processes (loop %d, DDS threads %d), memory locked where permitted\n",
        processes, bus::kLoopThreadPriority, bus::kDdsThreadPriority);
  return "";
}

}  // namespace

namespace {
/// Whether the run went on without process `name` (its loop figures describe its end, not the run).
bool WasLost(const DistributedFacts& f, const std::string& name) {
  for (const auto& l : f.lost) {
    if (AgentName(l.agent, f.followers) == name) return true;
  }
  return false;
}
}  // namespace

Overrun WorstOverrun(const DistributedFacts& f) {
  Overrun worst;
  for (const auto& p : f.processes) {
    if (!f.loops.contains(p.name) || WasLost(f, p.name)) continue;
    const auto& loop = f.loops[p.name];
    const double ratio = loop["deadline_overrun_ratio"].get<double>();
    if (ratio > worst.ratio) worst = {ratio, loop.value("deadline_overruns", 0LL), p.name};
  }
  return worst;
}

namespace {
/// Real time: how late the plant's controls came, against the lead (control_delay.h); not
/// measured in lock-step or without the plant's loop.json.
ControlDelay PlantControlDelay(const DistributedFacts& f) {
  const std::string plant = AgentName(f.followers + 1, f.followers);
  if (f.mode != Mode::kRealtime || !f.loops.contains(plant) || !(f.rate_hz > 0.0)) return {};
  return MeasureControlDelay(f.loops[plant], f.control_lead, 1.0 / f.rate_hz);
}
}  // namespace

nlohmann::json LostJson(const std::vector<LostAgent>& lost, int n) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& l : lost) {
    out.push_back(
        {{"name", AgentName(l.agent, n)}, {"follower", l.agent}, {"last_period", l.step}, {"reason", l.reason}});
  }
  return out;
}

namespace {
/// summary.json's "lost", "judged_followers" and "remaining_graph" of a run that went on without
/// some followers (--on-agent-loss continue); nothing when none was lost.
void AddLosses(nlohmann::json& summary, const DistributedFacts& f) {
  if (f.lost.empty() || !f.remaining) return;
  summary["lost"] = LostJson(f.lost, f.followers);
  summary["judged_followers"] = f.remaining->followers;
  nlohmann::json conditions = nlohmann::json::array();
  bool holds = true;
  for (const auto& c : f.remaining_conditions) {
    conditions.push_back(
        {{"name", c.name}, {"theorem", c.theorem}, {"lhs", c.lhs}, {"rhs", c.rhs}, {"holds", c.holds}});
    holds = holds && c.holds;
  }
  summary["remaining_graph"] = {{"followers", f.remaining->followers},
                                {"lambda_min", f.remaining->lambda_min},
                                {"theorem3_gain_conditions", conditions},
                                {"theorem3_gain_conditions_hold", holds},
                                {"note",
                                 "settling times, bounds_met and the steady state judge the followers that remained, "
                                 "over the whole run"}};
}
}  // namespace

namespace {

/// Every outage of every process's inputs (loop.json), in the order they began: when a link
/// was absent (the period ran without it, realtime_step.h) and when it came back.
nlohmann::json LinkOutages(const nlohmann::json& procs, double rate_hz) {
  struct Row {
    long long from;
    nlohmann::json j;
  };
  std::vector<Row> rows;
  const double h = rate_hz > 0.0 ? 1.0 / rate_hz : 0.0;
  for (const auto& p : procs) {
    if (!p.contains("loop")) continue;
    for (const auto& [input, v] : p["loop"]["inputs"].items()) {
      if (!v.contains("outages")) continue;
      for (const auto& o : v["outages"]) {
        const long long from = o[0].get<long long>();
        const bool back = !o[1].is_null();
        rows.push_back({from,
                        {{"process", p["name"]},
                         {"input", input},
                         {"dropped_period", from},
                         {"back_period", o[1]},
                         {"dropped_t", static_cast<double>(from) * h},
                         {"back_t", back ? nlohmann::json(o[1].get<double>() * h) : nlohmann::json(nullptr)}}});
      }
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.from < b.from; });
  nlohmann::json out = nlohmann::json::array();
  for (auto& r : rows) out.push_back(std::move(r.j));
  return out;
}

/// The terminal's lines on links that were absent for at least kReportedOutage periods.
constexpr long long kReportedOutage = 10;
constexpr int kOutageLines = 10;
std::string OutageLines(const nlohmann::json& summary) {
  if (!summary.contains("link_outages")) return "";
  std::string out;
  int shown = 0;
  int more = 0;
  for (const auto& o : summary["link_outages"]) {
    const long long from = o["dropped_period"].get<long long>();
    const long long to = o["back_period"].is_null() ? -1 : o["back_period"].get<long long>();
    if (to >= 0 && to - from < kReportedOutage) continue;
    if (shown == kOutageLines) {
      ++more;
      continue;
    }
    ++shown;
    out += Format("link: %s lost %s at t = %.3f s (period %lld), ", o["process"].get<std::string>().c_str(),
                  o["input"].get<std::string>().c_str(), o["dropped_t"].get<double>(), from);
    out += to < 0 ? std::string("not back by the end\n")
                  : Format("back at t = %.3f s (period %lld)\n", o["back_t"].get<double>(), to);
  }
  if (more > 0) out += Format("link: %d more outages of %lld periods or more in summary.json\n", more, kReportedOutage);
  for (const auto& p : summary["processes"]) {  // followers that heard nobody (loop.json "isolated")
    if (!p.contains("loop") || !p["loop"].contains("isolated")) continue;
    const double h = 1.0 / summary["loop"]["rate_hz"].get<double>();
    for (const auto& o : p["loop"]["isolated"]) {
      out += Format("cut off: %s heard neither the leader nor a neighbour from t = %.3f s ",
                    p["name"].get<std::string>().c_str(), o[0].get<double>() * h);
      out += o[1].is_null() ? std::string("to the end (its estimate was held)\n")
                            : Format("to %.3f s (its estimate was held)\n", o[1].get<double>() * h);
    }
  }
  return out;
}

}  // namespace

nlohmann::json AddDistributedFacts(nlohmann::json summary, const DistributedFacts& f) {
  summary["distributed"] = {
      {"domain", f.domain},
      {"partition", f.partition},
      {"discovery", EnumName(f.discovery)},
      {"transport", EnumName(f.transport)},
      {"control_lead", f.control_lead},
      {"hosts", f.hosts},
      {"security", f.security.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.security)},
      {"discovery_seconds", f.discovery_seconds},
      {"periods_per_second", f.run_seconds > 0 ? static_cast<double>(f.periods) / f.run_seconds : 0.0}};
  nlohmann::json procs = nlohmann::json::array();
  for (const auto& p : f.processes) {
    nlohmann::json j = {{"name", p.name},
                        {"pid", p.pid},
                        {"host", p.host},
                        {"exit", p.exit},
                        {"last_state", p.last_state},
                        {"last_period", p.last_period},
                        {"last_message", p.last_message},
                        {"clock_offset_s", p.clock_offset_s},
                        {"foreign_samples", p.foreign},
                        {"log", "logs/" + p.name + ".log"}};
    if (p.foreign > 0) j["foreign_first"] = p.foreign_from;
    if (f.loops.contains(p.name)) j["loop"] = f.loops[p.name];
    if (WasLost(f, p.name)) j["lost"] = true;
    procs.push_back(j);
  }
  if (f.mode == Mode::kRealtime) {
    // The worst process's figures (the first of equals, in launch order).
    double worst_overrun = -1.0;
    double worst_jitter = -1.0;
    std::string overrun_name;
    std::string jitter_name;
    for (const auto& p : procs) {
      if (!p.contains("loop") || p.contains("lost")) continue;
      const double ratio = p["loop"]["deadline_overrun_ratio"].get<double>();
      const double jitter = p["loop"]["jitter_us"]["p99"].get<double>();
      if (ratio > worst_overrun) {
        worst_overrun = ratio;
        overrun_name = p["name"];
      }
      if (jitter > worst_jitter) {
        worst_jitter = jitter;
        jitter_name = p["name"];
      }
    }
    summary["loop"] = {{"rate_hz", f.rate_hz},
                       {"deadline_overrun_ratio", std::max(0.0, worst_overrun)},
                       {"deadline_overrun_process", overrun_name},
                       {"jitter_p99_us", std::max(0.0, worst_jitter)},
                       {"jitter_p99_process", jitter_name},
                       {"overloaded", WorstOverrun(f).Overloaded()}};
  }
  summary["processes"] = procs;
  if (f.mode == Mode::kRealtime) summary["link_outages"] = LinkOutages(procs, f.rate_hz);
  if (const ControlDelay d = PlantControlDelay(f); d.measured) summary["control_delay"] = ControlDelayJson(d);
  AddLosses(summary, f);
  // Writers outside the run that tried to take part (their samples were dropped, not used).
  long long foreign = f.foreign_status;
  for (const auto& p : f.processes) foreign += p.foreign;
  summary["intruders"] = {
      {"samples_dropped", foreign}, {"status_rejected", f.foreign_status}, {"status_first", f.foreign_status_from}};
  return summary;
}

std::string FormatRunReport(const nlohmann::json& summary, const DistributedFacts& f, const std::string& dir) {
  std::string out = FormatSettlingTable(summary);
  if (summary.contains("loop")) {
    out += LoopTable(summary);
    out += SchedulingLine(summary, f.realtime_priority);
    out += OutageLines(summary);
    out += ControlDelayLine(PlantControlDelay(f));
    if (summary["loop"]["overloaded"].get<bool>())
      out += Format(
          "WARNING: overloaded: %s overran %.1f %% of its periods; this machine did not keep up with %d followers at "
          "%g Hz, so these figures describe the overload, not the protocol (try a lower --rate)\n",
          summary["loop"]["deadline_overrun_process"].get<std::string>().c_str(),
          100.0 * summary["loop"]["deadline_overrun_ratio"].get<double>(), f.followers, f.rate_hz);
    const auto& ss = summary["steady_state"];
    if (ss["position"].is_null()) {  // no period in the window: nothing was measured
      out += Format("steady state (t >= %.3f s): not measured, the run stopped before it\n", ss["from"].get<double>());
    } else {
      out += Format(
          "steady state (t >= %.3f s): max |x - x0| = %.3g, |v - v0| = %.3g, |xhat - x0| = %.3g, |vhat - v0| = "
          "%.3g\n",
          ss["from"].get<double>(), ss["position"].get<double>(), ss["velocity"].get<double>(),
          ss["position_estimate"].get<double>(), ss["velocity_estimate"].get<double>());
    }
  }
  for (const auto& l : f.lost)
    out += Format("WARNING: the run went on without %s after its period %lld: %s\n",
                  AgentName(l.agent, f.followers).c_str(), l.step, l.reason.c_str());
  if (!f.lost.empty() && f.remaining) {
    std::string judged;
    for (int i : f.remaining->followers) judged += (judged.empty() ? "" : ", ") + std::to_string(i);
    out += Format(
        "the settling times above judge followers %s (lambda_min of their graph %.4g; Theorem 3's gain "
        "conditions %s there)\n",
        judged.c_str(), f.remaining->lambda_min,
        summary.value("remaining_graph", nlohmann::json::object()).value("theorem3_gain_conditions_hold", false)
            ? "hold"
            : "do NOT hold");
  }
  for (const auto& p : f.processes) {
    if (p.foreign > 0)
      out += Format("WARNING: %s dropped %lld samples from writers outside the run (first: %s); none was used\n",
                    p.name.c_str(), p.foreign, p.foreign_from.c_str());
  }
  if (f.foreign_status > 0)
    out += Format("WARNING: the orchestrator rejected %lld status samples from writers outside the run (first: %s)\n",
                  f.foreign_status, f.foreign_status_from.c_str());
  out += Format("%lld periods in %.2f s (%.0f periods/s), discovery %.2f s; wrote %s/trajectory.csv and summary.json\n",
                f.periods, f.run_seconds, f.run_seconds > 0 ? static_cast<double>(f.periods) / f.run_seconds : 0.0,
                f.discovery_seconds, dir.c_str());
  return out;
}

}  // namespace ftc
