#include "ftc/verify_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "ftc/cli_common.h"
#include "ftc/graph.h"
#include "ftc/logging.h"
#include "ftc/run_output.h"
#include "ftc/scenario_yaml.h"
#include "ftc/verify_mpi.h"
#include "ftc/verify_search.h"
#include "ftc_version.h"

namespace ftc {

namespace {

using nlohmann::json;

/// One protocol's samples.
struct ProtocolRun {
  Scenario scenario;  ///< the verified scenario with this protocol
  Design design;
  GraphModel graph;
  std::vector<SampleOutcome> outcomes;  ///< ascending sample index
};

/// Everything the outputs are written from: a run, or the merge of a run's shards.
struct VerifyRun {
  Scenario base;
  SampleDistribution dist;
  std::uint64_t samples = 0;  ///< per protocol, over all shards
  int shard_index = 0, shard_count = 1;
  std::uint64_t first = 0, count = 0;  ///< this shard's samples
  std::vector<ProtocolRun> runs;
  double wall_s = 0.0;
  long long agent_steps = 0;
  int threads = 1;
};

ProtocolRun Prepare(const Scenario& base, Protocol p) {
  ProtocolRun r;
  r.scenario = base;
  r.scenario.protocol = p;
  r.graph = BuildGraphModel(r.scenario.graph);
  r.design = ComputeDesign(r.scenario, r.graph);
  return r;
}

std::vector<Protocol> Protocols(const std::string& name) {
  if (name == "autonomous") return {Protocol::kAutonomous};
  if (name == "non-autonomous") return {Protocol::kNonAutonomous};
  return {Protocol::kAutonomous, Protocol::kNonAutonomous};
}

std::string Num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string Short(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string Opt(const std::optional<double>& v) {
  return v ? Num(*v) : "";
}

json JsonOpt(const std::optional<double>& v) {
  if (!v.has_value()) return json(nullptr);
  return json(v.value());
}

void WriteOrThrow(const std::string& path, const std::string& text) {
  if (const std::string err = WriteTextFile(path, text); !err.empty()) throw std::runtime_error(err);
}

// ---- samples.csv: every sample, exactly (17 significant digits), so a merge recomputes the same.

constexpr const char* kCsvHeader =
    "protocol,sample,magnitude,scheme,euler_diverged_period,diverged_period,observer_velocity,observer_position,"
    "tracking";

std::string SamplesCsv(const VerifyRun& v) {
  std::ostringstream o;
  o << kCsvHeader << "\n";
  for (const ProtocolRun& r : v.runs) {
    const std::string p = ProtocolName(r.scenario.protocol);
    for (const SampleOutcome& s : r.outcomes) {
      o << p << ',' << s.index << ',' << Num(s.magnitude) << ',' << SchemeName(s.scheme) << ',' << s.euler_diverged
        << ',' << s.result.diverged_period << ',' << Opt(s.result.observer_velocity) << ','
        << Opt(s.result.observer_position) << ',' << Opt(s.result.tracking) << "\n";
    }
  }
  return o.str();
}

std::optional<double> ParseOpt(const std::string& f) {
  if (f.empty()) return std::nullopt;
  return std::stod(f);
}

/// Reads samples.csv of a shard into the runs (by protocol name). Throws naming file and line.
void ReadSamplesCsv(const std::string& path, std::vector<ProtocolRun>& runs) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  if (!std::getline(in, line) || line != kCsvHeader)
    throw std::runtime_error(path + ":1: not a samples.csv of ftc verify");
  for (int ln = 2; std::getline(in, line); ++ln) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    if (f.size() != 9) throw std::runtime_error(path + ":" + std::to_string(ln) + ": expected 9 fields");
    auto run = std::find_if(runs.begin(), runs.end(),
                            [&](const ProtocolRun& r) { return ProtocolName(r.scenario.protocol) == f[0]; });
    if (run == runs.end()) throw std::runtime_error(path + ":" + std::to_string(ln) + ": unexpected protocol " + f[0]);
    try {
      SampleOutcome s;
      s.index = std::stoull(f[1]);
      s.magnitude = std::stod(f[2]);
      s.scheme = f[3] == "implicit" ? Scheme::kImplicit : Scheme::kEuler;
      s.euler_diverged = std::stoll(f[4]);
      s.result.diverged_period = std::stoll(f[5]);
      s.result.observer_velocity = ParseOpt(f[6]);
      s.result.observer_position = ParseOpt(f[7]);
      s.result.tracking = ParseOpt(f[8]);
      run->outcomes.push_back(s);
    } catch (const std::logic_error&) {
      throw std::runtime_error(path + ":" + std::to_string(ln) + ": not a number where one is expected");
    }
  }
}

// ---- Replayable scenarios and explanations.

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

/// Runs the exceeding samples again with a 10x smaller step and the implicit scheme: if that
/// meets the bound, the exceedance was the discretisation's.
json Explain(const VerifyRun& v, const ProtocolRun& r, Metric m, const std::vector<const SampleOutcome*>& worst,
             const std::string& dir) {
  json list = json::array();
  if (worst.empty()) return list;
  Scenario fine = r.scenario;
  fine.simulation.scheme = Scheme::kImplicit;
  fine.simulation.dt /= 10.0;
  if (fine.simulation.period) *fine.simulation.period /= 10.0;
  std::vector<LaneStart> lanes;
  for (const SampleOutcome* o : worst) lanes.push_back(DrawSample(r.scenario, r.design, v.dist, o->index));
  BatchOptions bo;
  bo.threads = v.threads;
  const std::vector<LaneResult> again = SimulateBatch(fine, r.design, r.graph, lanes, bo);
  const double bound = BoundOf(r.design.bound, m);
  for (std::size_t k = 0; k < worst.size(); ++k) {
    const SampleOutcome& o = *worst[k];
    const std::string file = "exceed-" + FileStem(r, m) + "-" + std::to_string(o.index) + ".yaml";
    WriteOrThrow(dir + "/" + file, ScenarioToYaml(SampleScenario(v, r, o)));
    const std::optional<double> t = SettlingOf(o.result, m);
    std::optional<double> tf;
    if (again[k].diverged_period < 0) tf = SettlingOf(again[k], m);
    char fdt[32];
    std::snprintf(fdt, sizeof fdt, "%.6g", fine.simulation.dt);
    std::string why;
    if (tf && *tf <= bound) {
      why = std::string("discretisation: with the implicit scheme at dt = ") + fdt + " s it settles at " + Short(*tf) +
            " s, within the bound";
    } else if (tf) {
      why = std::string("a violation of the bound: with the implicit scheme at dt = ") + fdt +
            " s it still settles after it, at " + Short(*tf) + " s";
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

/// verify.json, the argmax scenarios and (for a whole run) the explained exceedances.
json WriteResults(const VerifyRun& v, const VerifyOptions& o, const std::string& dir) {
  const bool whole = v.shard_count == 1;
  json protocols = json::object();
  json exceedances = json::array();
  for (const ProtocolRun& r : v.runs) {
    json pj = json::object();
    long long reruns = 0, diverged = 0;
    for (const SampleOutcome& s : r.outcomes) {
      reruns += s.euler_diverged >= 0 ? 1 : 0;
      diverged += s.result.diverged_period >= 0 ? 1 : 0;
    }
    for (Metric m : kMetrics) {
      const double horizon = r.scenario.simulation.duration;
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
      if (!whole || o.explain <= 0) continue;
      std::vector<const SampleOutcome*> worst;
      for (const SampleOutcome& s : r.outcomes) {
        const auto t = SettlingOf(s.result, m);
        if (Exceeds(t, st.bound, horizon) && static_cast<int>(worst.size()) < o.explain) worst.push_back(&s);
      }
      for (auto& e : Explain(v, r, m, worst, dir)) exceedances.push_back(e);
    }
    pj["implicit_reruns"] = reruns;
    pj["diverged"] = diverged;
    protocols[ProtocolName(r.scenario.protocol)] = pj;
  }
  const Scenario& s = v.base;
  json j = {
      {"ftc_version", FTC_BUILD_VERSION},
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
      {"shard",
       whole ? json(nullptr)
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
  std::printf("%llu samples per protocol, %.3g agent-steps/s on %d threads, %.1f s; wrote %s/verify.json\n",
              j["samples"].get<unsigned long long>(), j["agent_steps_per_second"].get<double>(),
              j["threads"].get<int>(), j["wall_s"].get<double>(), dir.c_str());
}

int WriteAll(const VerifyRun& v, const VerifyOptions& o, std::string* used_dir) {
  const std::string dir = PrepareOutputDir(o.out, "verify", v.base);
  if (used_dir != nullptr) *used_dir = dir;
  WriteOrThrow(dir + "/scenario.yaml", ScenarioToYaml(v.base));
  WriteOrThrow(dir + "/samples.csv", SamplesCsv(v));
  const json j = WriteResults(v, o, dir);
  if (!o.quiet) PrintSummary(j, dir);
  return kExitOk;
}

}  // namespace

std::string ParseShard(const std::string& text, int* index, int* count) {
  int i = -1, n = 0;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> i >> slash >> n) || slash != '/' || !in.eof() || n < 1 || i < 0 || i >= n)
    return "--shard: expected i/n with 0 <= i < n (for example 0/4), got '" + text + "'";
  *index = i;
  *count = n;
  return "";
}

int RunVerify(const Scenario& s, const VerifyOptions& o, std::string* used_dir) {
  const VerifyRanks ranks;  // under mpirun: rank r runs part r of the samples, rank 0 writes
  if (ranks.size() > 1 && o.shard_count > 1) {
    Logf(Level::kError, "ftc verify: --shard with mpirun: the ranks already split the samples");
    return kExitInvalid;
  }
  const int part = ranks.size() > 1 ? ranks.rank() : o.shard_index;
  const int parts = ranks.size() > 1 ? ranks.size() : o.shard_count;
  VerifyRun v;
  v.base = s;
  v.dist = o.dist;
  v.samples = o.samples;
  v.shard_index = o.shard_index;
  v.shard_count = o.shard_count;
  v.first = o.samples * static_cast<std::uint64_t>(part) / static_cast<std::uint64_t>(parts);
  v.count = o.samples * static_cast<std::uint64_t>(part + 1) / static_cast<std::uint64_t>(parts) - v.first;
  v.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto t0 = std::chrono::steady_clock::now();
  for (Protocol p : Protocols(o.protocol)) {
    ProtocolRun r = Prepare(s, p);
    long long steps = 0;
    r.outcomes = ranks.Gather(
        RunSamples(r.scenario, r.design, r.graph, v.dist, v.first, v.count, v.threads, &steps, &g_stop_requested));
    v.agent_steps += ranks.Sum(steps);
    v.runs.push_back(std::move(r));
    if (g_stop_requested.load()) {
      Logf(Level::kError, "ftc verify: stopped by signal; nothing written");
      return kExitPartial;
    }
  }
  if (ranks.size() > 1) {
    if (ranks.rank() != 0) return kExitOk;  // rank 0 writes the whole run
    v.first = 0;
    v.count = v.samples;
  }
  v.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return WriteAll(v, o, used_dir);
}

int RunVerifyMerge(const std::vector<std::string>& dirs, const VerifyOptions& o, std::string* used_dir) {
  VerifyRun v;
  std::string scenario_text;
  std::set<int> shards;
  int count = 0;
  for (const std::string& dir : dirs) {
    std::ifstream jf(dir + "/verify.json");
    if (!jf) throw std::runtime_error("cannot read " + dir + "/verify.json (not an ftc verify --shard output)");
    const json j = json::parse(jf, nullptr, false);
    if (j.is_discarded() || !j.contains("shard") || !j["shard"].is_object())
      throw std::runtime_error(dir + "/verify.json: not the output of ftc verify --shard");
    std::ifstream sf(dir + "/scenario.yaml");
    const std::string text((std::istreambuf_iterator<char>(sf)), std::istreambuf_iterator<char>());
    const int n = j["shard"]["count"].get<int>();
    if (scenario_text.empty()) {
      scenario_text = text;
      count = n;
      v.base = ParseScenario(text, dir + "/scenario.yaml");
      v.dist.seed = j["seed"].get<std::uint64_t>();
      v.dist.min_magnitude = j["distribution"]["min_magnitude"].get<double>();
      v.dist.max_magnitude = j["distribution"]["max_magnitude"].get<double>();
      v.samples = j["samples"].get<std::uint64_t>();
      for (const auto& [p, unused] : j["protocols"].items()) {
        v.runs.push_back(Prepare(v.base, p == "autonomous" ? Protocol::kAutonomous : Protocol::kNonAutonomous));
      }
      std::sort(v.runs.begin(), v.runs.end(),
                [](const ProtocolRun& a, const ProtocolRun& b) { return a.scenario.protocol < b.scenario.protocol; });
    } else if (text != scenario_text || n != count || j["seed"].get<std::uint64_t>() != v.dist.seed ||
               j["samples"].get<std::uint64_t>() != v.samples) {
      throw std::runtime_error(dir + ": a shard of another run (scenario, seed, sample count or shard count differ)");
    }
    if (!shards.insert(j["shard"]["index"].get<int>()).second)
      throw std::runtime_error(dir + ": shard " + std::to_string(j["shard"]["index"].get<int>()) + " given twice");
    ReadSamplesCsv(dir + "/samples.csv", v.runs);
    v.wall_s += j["wall_s"].get<double>();
    v.agent_steps += j["agent_steps"].get<long long>();
    v.threads = std::max(v.threads, j["threads"].get<int>());
  }
  if (static_cast<int>(shards.size()) != count) {
    std::string missing;
    for (int i = 0; i < count; ++i)
      if (shards.count(i) == 0)
        missing += (missing.empty() ? "" : ", ") + std::to_string(i) + "/" + std::to_string(count);
    throw std::runtime_error("ftc verify --merge: missing shards " + missing);
  }
  for (ProtocolRun& r : v.runs) {
    std::sort(r.outcomes.begin(), r.outcomes.end(),
              [](const SampleOutcome& a, const SampleOutcome& b) { return a.index < b.index; });
    if (r.outcomes.size() != v.samples)
      throw std::runtime_error("ftc verify --merge: " + std::to_string(r.outcomes.size()) + " samples of " +
                               ProtocolName(r.scenario.protocol) + ", expected " + std::to_string(v.samples));
  }
  v.count = v.samples;
  if (o.threads > 0) v.threads = o.threads;
  return WriteAll(v, o, used_dir);
}

}  // namespace ftc
