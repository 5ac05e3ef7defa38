// `ftc verify` (verify_command.h): runs the samples in chunks and checkpoints each chunk, so
// that a signal or a crash loses at most the chunk in progress and `--resume DIR` continues
// the run to the outputs of one uninterrupted run; merges the outputs of shards.

#include "ftc/verify_command.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "ftc/cli_common.h"
#include "ftc/logging.h"
#include "ftc/run_output.h"
#include "ftc/scenario_yaml.h"
#include "ftc/verify_mpi.h"
#include "verify_run.h"

namespace ftc {

namespace {

using nlohmann::json;
using verify_run::ProtocolRun;
using verify_run::VerifyRun;

std::vector<Protocol> Protocols(VerifyProtocols which) {
  switch (which) {
    case VerifyProtocols::kAutonomous:
      return {Protocol::kAutonomous};
    case VerifyProtocols::kNonAutonomous:
      return {Protocol::kNonAutonomous};
    case VerifyProtocols::kBoth:
      break;
  }
  return {Protocol::kAutonomous, Protocol::kNonAutonomous};
}

/// The run of shard part/parts of the options' samples.
VerifyRun NewRun(const Scenario& s, const VerifyOptions& o, int part, int parts) {
  VerifyRun v;
  v.base = s;
  v.dist = o.dist;
  v.samples = o.samples;
  v.shard_index = o.shard_index;
  v.shard_count = o.shard_count;
  v.first = o.samples * static_cast<std::uint64_t>(part) / static_cast<std::uint64_t>(parts);
  v.count = o.samples * static_cast<std::uint64_t>(part + 1) / static_cast<std::uint64_t>(parts) - v.first;
  v.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (Protocol p : Protocols(o.protocol)) v.runs.push_back(verify_run::Prepare(s, p));
  return v;
}

/// A finished run's outputs: samples.csv, verify.json, the replayable scenarios; the summary.
void WriteOutputs(const VerifyRun& v, const VerifyOptions& o, const std::string& dir) {
  verify_run::WriteOrThrow(dir + "/scenario.yaml", ScenarioToYaml(v.base));
  verify_run::WriteOrThrow(dir + "/samples.csv", verify_run::SamplesCsv(v));
  const json j = verify_run::WriteResults(v, o, dir);
  if (!o.quiet) verify_run::PrintSummary(j, dir);
}

// ---- The checkpoint: samples.csv grows by a chunk at a time; checkpoint.json holds the rest.

/// What --resume needs besides scenario.yaml and samples.csv: the sampling, the shard, the
/// options that shape the outputs, and the work done so far.
json CheckpointJson(const VerifyRun& v, const VerifyOptions& o) {
  return {{"what", "ftc verify checkpoint: continue with ftc verify --resume DIR"},
          {"seed", v.dist.seed},
          {"min_magnitude", v.dist.min_magnitude},
          {"max_magnitude", v.dist.max_magnitude},
          {"samples", v.samples},
          {"shard_index", v.shard_index},
          {"shard_count", v.shard_count},
          {"protocol", EnumName(o.protocol)},
          {"explain", o.explain},
          {"search", o.search_evals},
          {"wall_s", v.wall_s},
          {"agent_steps", v.agent_steps}};
}

/// samples.csv opened for appending, one chunk of rows at a time, each flushed to the kernel.
class CsvAppender {
 public:
  CsvAppender(std::string path, bool fresh) : path_(std::move(path)) {
    file_ = std::fopen(path_.c_str(), fresh ? "w" : "a");
    if (file_ == nullptr) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
    if (fresh) Write(std::string(verify_run::kCsvHeader) + "\n");
  }
  CsvAppender(const CsvAppender&) = delete;
  CsvAppender& operator=(const CsvAppender&) = delete;
  ~CsvAppender() { std::fclose(file_); }
  void Write(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0)
      throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

/// Samples per chunk: a few blocks of 64 lanes per thread, so that the threads stay busy on the
/// implicit reruns (about half a chunk) and a stop loses little.
std::uint64_t ChunkSize(int threads) {
  return 512ULL * static_cast<std::uint64_t>(std::max(1, threads));
}

/// Runs protocol run r's samples from where it stands to the shard's end, a chunk at a time;
/// after each chunk, its rows go to samples.csv and the totals to checkpoint.json. A stop
/// request discards the chunk in progress and marks the run stopped.
void RunChunks(VerifyRun& v, ProtocolRun& r, const VerifyOptions& o, const std::string& dir, CsvAppender& csv,
               std::chrono::steady_clock::time_point t0, double wall_before) {
  const std::uint64_t chunk = ChunkSize(v.threads);
  while (r.outcomes.size() < v.count) {
    const std::uint64_t done = r.outcomes.size();
    const std::uint64_t n = std::min(chunk, v.count - done);
    long long steps = 0;
    std::vector<SampleOutcome> out =
        RunSamples(r.scenario, r.design, r.graph, v.dist, v.first + done, n, v.threads, &steps, &g_stop_requested);
    v.wall_s = wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (g_stop_requested.load()) {
      v.stopped = true;
      return;
    }
    r.outcomes.insert(r.outcomes.end(), out.begin(), out.end());
    v.agent_steps += steps;
    csv.Write(verify_run::SamplesCsvRows(r, done));
    WriteJsonAtomic(dir + "/checkpoint.json", CheckpointJson(v, o));
  }
}

/// Runs what is left of v (all of it, or the rest of a resumed run) in dir, then writes the
/// outputs: whole, or marked partial and stopped with the samples finished.
int RunAndWrite(VerifyRun& v, const VerifyOptions& o, const std::string& dir, bool fresh, std::string* used_dir) {
  if (used_dir != nullptr) *used_dir = dir;
  {
    CsvAppender csv(dir + "/samples.csv", fresh);
    const auto t0 = std::chrono::steady_clock::now();
    const double wall_before = v.wall_s;
    for (ProtocolRun& r : v.runs) {
      RunChunks(v, r, o, dir, csv, t0, wall_before);
      if (v.stopped) break;
    }
  }
  if (v.stopped) {
    const json j = verify_run::WriteResults(v, o, dir);
    if (!o.quiet) verify_run::PrintSummary(j, dir);
    std::uint64_t done = 0;
    for (const ProtocolRun& r : v.runs) done += r.outcomes.size();
    Logf(Level::kError,
         "ftc verify: stopped by signal after %llu of %llu samples (every protocol); the results in %s are partial; "
         "continue with: ftc verify --resume %s",
         static_cast<unsigned long long>(done), static_cast<unsigned long long>(v.count) * v.runs.size(), dir.c_str(),
         dir.c_str());
    return kExitPartial;
  }
  WriteOutputs(v, o, dir);
  std::remove((dir + "/checkpoint.json").c_str());
  return kExitOk;
}

/// Under mpirun: rank r runs part r of the samples (no checkpoint), rank 0 writes the whole run.
int RunVerifyRanks(const Scenario& s, const VerifyOptions& o, const VerifyRanks& ranks, std::string* used_dir) {
  VerifyRun v = NewRun(s, o, ranks.rank(), ranks.size());
  const auto t0 = std::chrono::steady_clock::now();
  for (ProtocolRun& r : v.runs) {
    long long steps = 0;
    r.outcomes = ranks.Gather(
        RunSamples(r.scenario, r.design, r.graph, v.dist, v.first, v.count, v.threads, &steps, &g_stop_requested));
    v.agent_steps += ranks.Sum(steps);
    if (g_stop_requested.load()) {
      Logf(Level::kError, "ftc verify: stopped by signal; under mpirun nothing is written");
      return kExitPartial;
    }
  }
  if (ranks.rank() != 0) return kExitOk;
  v.first = 0;
  v.count = v.samples;
  v.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string dir = PrepareOutputDir(o.out, "verify", v.base);
  if (used_dir != nullptr) *used_dir = dir;
  WriteOutputs(v, o, dir);
  return kExitOk;
}

json ReadJsonFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path + " (" + what + ")");
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::runtime_error(path + ": not " + what);
  return j;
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
  const VerifyRanks ranks;
  if (ranks.size() > 1 && o.shard_count > 1) {
    Logf(Level::kError, "ftc verify: --shard with mpirun: the ranks already split the samples");
    return kExitInvalid;
  }
  if (ranks.size() > 1) return RunVerifyRanks(s, o, ranks, used_dir);
  VerifyRun v = NewRun(s, o, o.shard_index, o.shard_count);
  const std::string dir = PrepareOutputDir(o.out, "verify", v.base);
  verify_run::WriteOrThrow(dir + "/scenario.yaml", ScenarioToYaml(v.base));
  WriteJsonAtomic(dir + "/verify.json", PartialPlaceholder("verify"));
  WriteJsonAtomic(dir + "/checkpoint.json", CheckpointJson(v, o));
  return RunAndWrite(v, o, dir, /*fresh=*/true, used_dir);
}

int RunVerifyResume(const std::string& dir, const VerifyOptions& cli, std::string* used_dir) {
  const json cp = ReadJsonFile(dir + "/checkpoint.json", "the checkpoint of a stopped ftc verify run");
  VerifyOptions o = cli;
  const auto field = [&](const char* key, auto& value) {
    try {
      value = cp.at(key).get<std::remove_reference_t<decltype(value)>>();
    } catch (const json::exception&) {
      throw std::runtime_error(dir + "/checkpoint.json: '" + key + "' is missing or of the wrong type");
    }
  };
  field("seed", o.dist.seed);
  field("min_magnitude", o.dist.min_magnitude);
  field("max_magnitude", o.dist.max_magnitude);
  field("samples", o.samples);
  field("shard_index", o.shard_index);
  field("shard_count", o.shard_count);
  std::string protocol;
  field("protocol", protocol);
  field("explain", o.explain);
  field("search", o.search_evals);
  if (o.samples < 1 || o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count ||
      !(o.dist.min_magnitude > 0.0 && o.dist.min_magnitude <= o.dist.max_magnitude))
    throw std::runtime_error(dir + "/checkpoint.json: samples, shard or magnitudes out of range");
  if (const auto p = ParseEnum<VerifyProtocols>(protocol))
    o.protocol = *p;
  else
    throw std::runtime_error(dir + "/checkpoint.json: 'protocol' is '" + protocol + "' (" +
                             EnumChoices<VerifyProtocols>(", ") + ")");
  std::ifstream sf(dir + "/scenario.yaml");
  const std::string text((std::istreambuf_iterator<char>(sf)), std::istreambuf_iterator<char>());
  if (text.empty()) throw std::runtime_error("cannot read " + dir + "/scenario.yaml (the scenario of the stopped run)");
  VerifyRun v = NewRun(ParseScenario(text, dir + "/scenario.yaml"), o, o.shard_index, o.shard_count);
  v.wall_s = cp.value("wall_s", 0.0);
  v.agent_steps = cp.value("agent_steps", 0LL);
  verify_run::ReadSamplesCsv(dir + "/samples.csv", v.runs, /*tolerate_torn_tail=*/true);
  // The finished samples: a prefix of each protocol's, in order, the later protocols empty until
  // the earlier ones are full (the order the run writes them in).
  bool earlier_full = true;
  for (ProtocolRun& r : v.runs) {
    for (std::size_t k = 0; k < r.outcomes.size(); ++k) {
      if (r.outcomes[k].index != v.first + k || k >= v.count || !earlier_full)
        throw std::runtime_error(dir + "/samples.csv: " + ProtocolName(r.scenario.protocol) + " sample " +
                                 std::to_string(r.outcomes[k].index) + " is out of place for a resumable run");
    }
    earlier_full = r.outcomes.size() == v.count;
  }
  // Rewrite samples.csv with exactly those rows (a torn last line goes), then append.
  verify_run::WriteOrThrow(dir + "/samples.csv", verify_run::SamplesCsv(v));
  WriteJsonAtomic(dir + "/verify.json", PartialPlaceholder("verify"));
  if (!o.quiet) {
    std::uint64_t done = 0;
    for (const ProtocolRun& r : v.runs) done += r.outcomes.size();
    std::printf("resuming %s: %llu of %llu samples done\n", dir.c_str(), static_cast<unsigned long long>(done),
                static_cast<unsigned long long>(v.count) * v.runs.size());
  }
  return RunAndWrite(v, o, dir, /*fresh=*/false, used_dir);
}

int RunVerifyMerge(const std::vector<std::string>& dirs, const VerifyOptions& o, std::string* used_dir) {
  VerifyRun v;
  std::string scenario_text;
  std::set<int> shards;
  int count = 0;
  for (const std::string& dir : dirs) {
    const json j = ReadJsonFile(dir + "/verify.json", "the output of ftc verify --shard");
    if (!j.contains("shard") || !j["shard"].is_object())
      throw std::runtime_error(dir + "/verify.json: not the output of ftc verify --shard");
    if (j.value("stopped", false) || !j.contains("samples"))
      throw std::runtime_error(dir + ": this shard did not finish; complete it with ftc verify --resume " + dir);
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
        const std::optional<Protocol> protocol = ParseEnum<Protocol>(p);
        if (!protocol) throw std::runtime_error("unknown protocol '" + p + "'");
        v.runs.push_back(verify_run::Prepare(v.base, *protocol));
      }
      std::sort(v.runs.begin(), v.runs.end(),
                [](const ProtocolRun& a, const ProtocolRun& b) { return a.scenario.protocol < b.scenario.protocol; });
    } else if (text != scenario_text || n != count || j["seed"].get<std::uint64_t>() != v.dist.seed ||
               j["samples"].get<std::uint64_t>() != v.samples) {
      throw std::runtime_error(dir + ": a shard of another run (scenario, seed, sample count or shard count differ)");
    }
    if (!shards.insert(j["shard"]["index"].get<int>()).second)
      throw std::runtime_error(dir + ": shard " + std::to_string(j["shard"]["index"].get<int>()) + " given twice");
    verify_run::ReadSamplesCsv(dir + "/samples.csv", v.runs);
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
  const std::string dir = PrepareOutputDir(o.out, "verify", v.base);
  if (used_dir != nullptr) *used_dir = dir;
  WriteOutputs(v, o, dir);
  return kExitOk;
}

}  // namespace ftc
