// verify.json of `ftc verify`, its replayable scenarios (argmax-*, exceed-*, search-*) and the
// explanations of the samples that exceed a bound (verify_run.h, docs/verify.md).

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "ftc/run_output.h"
#include "ftc/scenario_yaml.h"
#include "ftc/verify_search.h"
#include "ftc_version.h"
#include "verify_run.h"

namespace ftc::verify_run {

using nlohmann::json;

namespace {

/// The scenario that replays sample `index` with `ftc simulate` (its scheme included).
Scenario SampleScenario(const VerifyRun& v, const ProtocolRun& r, const SampleOutcome& o) {
  Scenario s = LaneScenario(r.scenario, DrawSample(r.scenario, r.design, v.dist, o.index));
  s.simulation.scheme = o.scheme;
  s.name = r.scenario.name + "-" + ProtocolName(r.scenario.protocol) + "-sample-" + std::to_string(o.index);
  return s;
}

std::string FileStem(const ProtocolRun& r, Metric m) {
  return ProtocolName(r.scenario.protocol) + "-" + MetricName(m);
}

/// The exceeding samples of one protocol to explain, per metric, and their reruns with the
/// implicit scheme at a 10x smaller step (FinerReruns): if that meets the bound, the
/// exceedance was the discretisation's.
struct Finer {
  Scenario scenario;                   ///< the protocol's scenario, implicit, dt / 10
  std::vector<std::uint64_t> samples;  ///< the samples rerun, ascending, each once
  std::vector<LaneResult> results;     ///< results[k] is samples[k]'s
  const LaneResult& Of(std::uint64_t index) const {
    return results[static_cast<std::size_t>(std::lower_bound(samples.begin(), samples.end(), index) - samples.begin())];
  }
};

/// One batch for every metric's exceeding samples of protocol run r (a sample that exceeds two
/// bounds is run once), over v's threads.
Finer FinerReruns(const VerifyRun& v, const ProtocolRun& r,
                  const std::vector<std::vector<const SampleOutcome*>>& worst) {
  Finer f;
  f.scenario = r.scenario;
  f.scenario.simulation.scheme = Scheme::kImplicit;
  f.scenario.simulation.dt /= 10.0;
  if (f.scenario.simulation.period) *f.scenario.simulation.period /= 10.0;
  for (const auto& list : worst)
    for (const SampleOutcome* o : list) f.samples.push_back(o->index);
  std::sort(f.samples.begin(), f.samples.end());
  f.samples.erase(std::unique(f.samples.begin(), f.samples.end()), f.samples.end());
  if (f.samples.empty()) return f;
  std::vector<LaneStart> lanes;
  for (std::uint64_t index : f.samples) lanes.push_back(DrawSample(r.scenario, r.design, v.dist, index));
  BatchOptions bo;
  bo.threads = v.threads;
  f.results = SimulateBatch(f.scenario, r.design, r.graph, lanes, bo);
  return f;
}

/// The explanations of metric m's exceeding samples `worst`, from their finer reruns.
json Explain(const VerifyRun& v, const ProtocolRun& r, Metric m, const std::vector<const SampleOutcome*>& worst,
             const Finer& finer, const std::string& dir) {
  json list = json::array();
  const Scenario& fine = finer.scenario;
  const double bound = BoundOf(r.design.bound, m);
  for (std::size_t k = 0; k < worst.size(); ++k) {
    const SampleOutcome& o = *worst[k];
    const std::string file = "exceed-" + FileStem(r, m) + "-" + std::to_string(o.index) + ".yaml";
    WriteOrThrow(dir + "/" + file, ScenarioToYaml(SampleScenario(v, r, o)));
    const std::optional<double> t = SettlingOf(o.result, m);
    std::optional<double> tf;
    const LaneResult& again = finer.Of(o.index);
    if (again.diverged_period < 0) tf = SettlingOf(again, m);
    char fdt[32];
    std::snprintf(fdt, sizeof fdt, "%.6g", fine.simulation.dt);
    std::string why;
    if (tf && *tf <= bound) {
      why = std::string("discretisation: with the implicit scheme at dt = ") + fdt + " s it settles at " + Short(*tf) +
            " s, within the bound";
    } else if (tf) {
      // A directed graph has no theorem behind its bound (design.h): late is late, not a violation.
      why = std::string(r.design.not_guaranteed.empty() ? "a violation of the bound"
                                                        : "later than the (not guaranteed) target") +
            ": with the implicit scheme at dt = " + fdt + " s it still settles after it, at " + Short(*tf) + " s";
    } else {
      why = std::string("not settled with the implicit scheme at dt = ") + fdt +
            " s either: a violation of the bound, or a tolerance below what the sampled laws reach";
    }
    list.push_back({{"protocol", ProtocolName(r.scenario.protocol)},
                    {"metric", MetricName(m)},
                    {"sample", o.index},
                    {"settling", JsonOpt(t)},
                    {"bound", bound},
                    {"scheme", SchemeName(o.scheme)},
                    {"euler_diverged_period", o.euler_diverged},
                    {"diverged_period", o.result.diverged_period},
                    {"file", file},
                    {"finer", {{"scheme", "implicit"}, {"dt", fine.simulation.dt}, {"settling", JsonOpt(tf)}}},
                    {"explanation", why}});
  }
  return list;
}

/// --search from the Monte-Carlo's worst sample (verify_search.h); writes search-P-M.yaml.
json SearchFrom(const VerifyRun& v, const ProtocolRun& r, Metric m, const MetricStats& st, const VerifyOptions& o,
                const std::string& dir) {
  const LaneStart from = DrawSample(r.scenario, r.design, v.dist, st.argmax);
  const SearchResult sr =
      SearchWorst(r.scenario, r.design, r.graph, v.dist, m, from, o.search_evals, v.dist.seed + st.argmax);
  Scenario found = LaneScenario(r.scenario, sr.start);
  found.simulation.scheme = sr.scheme;
  found.name = r.scenario.name + "-" + ProtocolName(r.scenario.protocol) + "-search-" + MetricName(m);
  const std::string file = "search-" + FileStem(r, m) + ".yaml";
  WriteOrThrow(dir + "/" + file, ScenarioToYaml(found));
  const double bound = BoundOf(r.design.bound, m);
  return {{"worst", sr.settled ? json(sr.worst) : json(nullptr)},
          {"worst_over_bound", sr.settled ? json(sr.worst / bound) : json(nullptr)},
          {"exceeds",
           Exceeds(sr.settled ? std::optional<double>(sr.worst) : std::nullopt, bound, r.scenario.simulation.duration)},
          {"monte_carlo_worst", JsonOpt(st.worst)},
          {"start_sample", st.argmax},
          {"evaluations", sr.evaluations},
          {"scheme", SchemeName(sr.scheme)},
          {"magnitude", StartMagnitude(sr.start)},
          {"file", file},
          {"method", "NLopt GN_CRS2_LM (3/4 of the runs) then LN_SBPLX, over sign(z) 10^(lo + (hi - lo)|z|)"}};
}

json StatsJson(const MetricStats& st, const std::string& argmax_file) {
  json j = {{"worst", JsonOpt(st.worst)},
            {"bound", st.bound},
            {"worst_over_bound", st.worst ? json(*st.worst / st.bound) : json(nullptr)},
            {"p50", JsonOpt(st.p50)},
            {"p90", JsonOpt(st.p90)},
            {"p99", JsonOpt(st.p99)},
            {"argmax", argmax_file},
            {"argmax_sample", st.argmax},
            {"settled", st.settled},
            {"not_settled", st.not_settled},
            {"exceeded", st.exceeded}};
  return j;
}

}  // namespace

json WriteResults(const VerifyRun& v, const VerifyOptions& o, const std::string& dir) {
  const bool whole = v.shard_count == 1 && !v.stopped;  // only a whole run searches and explains
  json protocols = json::object();
  json exceedances = json::array();
  for (const ProtocolRun& r : v.runs) {
    json pj = json::object();
    long long reruns = 0, diverged = 0;
    for (const SampleOutcome& s : r.outcomes) {
      reruns += s.euler_diverged >= 0 ? 1 : 0;
      diverged += s.result.diverged_period >= 0 ? 1 : 0;
    }
    const double horizon = r.scenario.simulation.duration;
    // The exceeding samples to explain, per metric (the first o.explain of each), rerun in one batch.
    std::vector<std::vector<const SampleOutcome*>> worst(std::size(kMetrics));
    for (std::size_t mi = 0; whole && mi < std::size(kMetrics); ++mi) {
      const double bound = BoundOf(r.design.bound, kMetrics[mi]);
      for (const SampleOutcome& s : r.outcomes) {
        if (static_cast<int>(worst[mi].size()) >= o.explain) break;
        if (Exceeds(SettlingOf(s.result, kMetrics[mi]), bound, horizon)) worst[mi].push_back(&s);
      }
    }
    const Finer finer = FinerReruns(v, r, worst);
    for (std::size_t mi = 0; mi < std::size(kMetrics); ++mi) {
      const Metric m = kMetrics[mi];
      const MetricStats st = Summarize(r.outcomes, m, BoundOf(r.design.bound, m), horizon);
      std::string file;
      const auto it = std::find_if(r.outcomes.begin(), r.outcomes.end(),
                                   [&](const SampleOutcome& s) { return s.index == st.argmax; });
      if (it != r.outcomes.end()) {
        file = "argmax-" + FileStem(r, m) + ".yaml";
        WriteOrThrow(dir + "/" + file, ScenarioToYaml(SampleScenario(v, r, *it)));
      }
      pj[MetricName(m)] = StatsJson(st, file);
      if (whole && o.search_evals > 0 && it != r.outcomes.end())
        pj[MetricName(m)]["search"] = SearchFrom(v, r, m, st, o, dir);
      for (auto& e : Explain(v, r, m, worst[mi], finer, dir)) exceedances.push_back(e);
    }
    // Whether a theorem stands behind the bounds (not for a directed graph: design.h).
    pj["bounds_guaranteed"] = r.design.not_guaranteed.empty();
    pj["not_guaranteed"] = r.design.not_guaranteed.empty() ? json(nullptr) : json(r.design.not_guaranteed);
    pj["completed"] = r.outcomes.size();
    pj["implicit_reruns"] = reruns;
    pj["diverged"] = diverged;
    protocols[ProtocolName(r.scenario.protocol)] = pj;
  }
  const Scenario& s = v.base;
  json j = {{"ftc_version", FTC_BUILD_VERSION},
            {"scenario", s.name},
            {"samples", v.samples},
            {"seed", v.dist.seed},
            {"distribution",
             {{"states",
               "sign * 10^u, u uniform in [log10 min_magnitude, log10 max_magnitude], sign +/- 1/2 each; "
               "leader x0, v0 and every follower's x, v, xhat, vhat"},
              {"min_magnitude", v.dist.min_magnitude},
              {"max_magnitude", v.dist.max_magnitude},
              {"disturbance",
               "sine/cosine: amplitude uniform in [0, delta_i - |offset|], phase shift uniform in "
               "[0, 2 pi); constant: uniform in [-delta_i, delta_i]; piecewise: as declared"}}},
            {"scheme", SchemeName(s.simulation.scheme)},
            {"dt", s.simulation.dt},
            {"period", s.Period()},
            {"duration", s.simulation.duration},
            {"tolerance", s.simulation.tolerance},
            {"protocols", protocols},
            {"exceedances", exceedances},
            {"partial", !whole},
            {"stopped", v.stopped},
            {"shard",
             v.shard_count == 1
                 ? json(nullptr)
                 : json{{"index", v.shard_index}, {"count", v.shard_count}, {"first", v.first}, {"samples", v.count}}},
            {"wall_s", v.wall_s},
            {"threads", v.threads},
            {"agent_steps", v.agent_steps},
            {"agent_steps_per_second", v.wall_s > 0.0 ? static_cast<double>(v.agent_steps) / v.wall_s : 0.0}};
  WriteJsonAtomic(dir + "/verify.json", j);
  return j;
}

void PrintSummary(const json& j, const std::string& dir) {
  std::printf("%-16s %-18s %12s %10s %10s %10s %10s %8s\n", "protocol", "settling time", "worst [s]", "bound [s]",
              "worst/bnd", "p50 [s]", "p99 [s]", "exceed");
  auto cell = [](const json& v) { return v.is_null() ? std::string("never") : Num(v.get<double>()).substr(0, 8); };
  for (const auto& [p, pj] : j["protocols"].items()) {
    for (Metric m : kMetrics) {
      const json& st = pj[MetricName(m)];
      std::printf("%-16s %-18s %12s %10.4g %10s %10s %10s %8lld\n", p.c_str(), MetricName(m).c_str(),
                  cell(st["worst"]).c_str(), st["bound"].get<double>(), cell(st["worst_over_bound"]).c_str(),
                  cell(st["p50"]).c_str(), cell(st["p99"]).c_str(), st["exceeded"].get<long long>());
    }
  }
  for (const auto& [p, pj] : j["protocols"].items()) {
    for (Metric m : kMetrics) {
      if (!pj[MetricName(m)].contains("search")) continue;
      const json& sj = pj[MetricName(m)]["search"];
      std::printf("search: %s %s: worst %s s after %d runs (Monte-Carlo %s s), %s\n", p.c_str(), MetricName(m).c_str(),
                  cell(sj["worst"]).c_str(), sj["evaluations"].get<int>(), cell(sj["monte_carlo_worst"]).c_str(),
                  sj["file"].get<std::string>().c_str());
    }
  }
  for (const auto& e : j["exceedances"]) {
    std::printf("exceeded: %s %s sample %llu (%s): %s\n", e["protocol"].get<std::string>().c_str(),
                e["metric"].get<std::string>().c_str(), e["sample"].get<unsigned long long>(),
                e["file"].get<std::string>().c_str(), e["explanation"].get<std::string>().c_str());
  }
  for (const auto& [p, pj] : j["protocols"].items()) {
    if (pj.value("bounds_guaranteed", true)) continue;
    std::printf("NOT GUARANTEED (%s): %s; the bounds above are targets\n", p.c_str(),
                pj["not_guaranteed"].get<std::string>().c_str());
  }
  std::string done;  // a stopped run: how far each protocol got
  if (j.value("stopped", false)) {
    for (const auto& [p, pj] : j["protocols"].items())
      done +=
          (done.empty() ? "PARTIAL (stopped): " : ", ") + p + " " + std::to_string(pj["completed"].get<long long>());
    done += " of ";
  }
  std::printf("%s%llu samples per protocol, %.3g agent-steps/s on %d threads, %.1f s; wrote %s/verify.json\n",
              done.c_str(), j["samples"].get<unsigned long long>(), j["agent_steps_per_second"].get<double>(),
              j["threads"].get<int>(), j["wall_s"].get<double>(), dir.c_str());
  std::fflush(stdout);
}

}  // namespace ftc::verify_run
