#include "ftc/loop_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ftc {

Percentiles ComputePercentiles(std::vector<double> v) {
  Percentiles p;
  p.count = v.size();
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    const auto idx = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, idx == 0 ? 0 : idx - 1)];
  };
  p.p50 = rank(0.50);
  p.p99 = rank(0.99);
  p.max = v.back();
  return p;
}

namespace {
nlohmann::json Json(const Percentiles& p) {
  return {{"p50", p.p50}, {"p99", p.p99}, {"max", p.max}, {"count", p.count}};
}

/// The most outages a loop.json lists per input (the count says how many there were).
constexpr std::size_t kMaxOutagesListed = 64;

/// Outages as [[from, to], ...], to = null when the input never came back; the longest first
/// when there are more than fit.
nlohmann::json Outages(std::vector<std::pair<long long, long long>> runs, long long periods) {
  auto length = [periods](const std::pair<long long, long long>& r) {
    return (r.second < 0 ? periods : r.second) - r.first;
  };
  if (runs.size() > kMaxOutagesListed) {
    std::stable_sort(runs.begin(), runs.end(), [&](const auto& a, const auto& b) { return length(a) > length(b); });
    runs.resize(kMaxOutagesListed);
    std::sort(runs.begin(), runs.end());
  }
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : runs)
    out.push_back({r.first, r.second < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.second)});
  return out;
}
}  // namespace

nlohmann::json LoopStats::ToJson(double rate_hz) const {
  nlohmann::json j;
  const auto periods = static_cast<long long>(jitter_us_.size());
  j["rate_hz"] = rate_hz;
  j["periods"] = periods;
  j["jitter_us"] = Json(ComputePercentiles(jitter_us_));
  j["input_wait_us"] = Json(ComputePercentiles(wait_us_));
  j["compute_us"] = Json(ComputePercentiles(compute_us_));
  j["deadline_overruns"] = overruns_;
  j["deadline_overrun_ratio"] = periods > 0 ? static_cast<double>(overruns_) / static_cast<double>(periods) : 0.0;
  nlohmann::json in = nlohmann::json::object();
  for (const auto& [name, c] : inputs_) {
    in[name] = {{"age_us", Json(ComputePercentiles(c.age_us))},
                {"transit_us", Json(ComputePercentiles(c.transit_us))},
                {"stale", c.stale},
                {"missing", c.missing},
                {"rejected", c.rejected},
                {"outage_count", c.outages.size()},
                {"outages", Outages(c.outages, periods)}};
    if (!c.lateness_us.empty()) in[name]["lateness_us"] = Json(ComputePercentiles(c.lateness_us));
  }
  j["inputs"] = in;
  if (!isolated_.empty()) j["isolated"] = Outages(isolated_, periods);
  if (!scheduling_.empty()) j["scheduling"] = scheduling_;
  if (!note_.empty()) j["note"] = note_;
  return j;
}

std::string LoopStats::TimelineCsv() const {
  std::string out = "k,wake_late_us,input_wait_us,compute_us,late_inputs\n";
  std::size_t next = 0;
  char line[128];
  for (std::size_t k = 0; k < jitter_us_.size(); ++k) {
    std::snprintf(line, sizeof line, "%zu,%.1f,%.1f,%.1f,", k, jitter_us_[k], wait_us_[k], compute_us_[k]);
    out += line;
    if (next < late_periods_.size() && late_periods_[next].first == static_cast<long long>(k)) {
      const std::size_t from = late_periods_[next].second;
      const std::size_t to = next + 1 < late_periods_.size() ? late_periods_[next + 1].second : period_late_from_;
      for (std::size_t e = from; e < to; ++e) out += (e == from ? "" : " ") + names_[late_indices_[e]];
      ++next;
    }
    out += "\n";
  }
  return out;
}

}  // namespace ftc
