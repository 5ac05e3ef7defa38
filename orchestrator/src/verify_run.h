#pragma once
// Private to `ftc verify` (verify_command.cc runs and checkpoints, verify_csv.cc reads and
// writes samples.csv, verify_results.cc writes verify.json, the replayable scenarios and the
// explanations): the run they share.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/scenario.h"
#include "ftc/verify.h"
#include "ftc/verify_command.h"

namespace ftc::verify_run {

/// One protocol's samples.
struct ProtocolRun {
  Scenario scenario;  ///< the verified scenario with this protocol
  Design design;
  GraphModel graph;
  std::vector<SampleOutcome> outcomes;  ///< ascending sample index, from VerifyRun::first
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
  bool stopped = false;  ///< stopped by a signal: outcomes hold the samples finished, in chunks
};

ProtocolRun Prepare(const Scenario& base, Protocol p);

std::string Num(double v);    ///< %.17g: read back exactly
std::string Short(double v);  ///< %.6g: for messages
nlohmann::json JsonOpt(const std::optional<double>& v);
void WriteOrThrow(const std::string& path, const std::string& text);

/// samples.csv: its header line (without newline), the rows of one protocol's outcomes from
/// position `from` on, and the whole file.
extern const char* const kCsvHeader;
std::string SamplesCsvRows(const ProtocolRun& r, std::size_t from);
std::string SamplesCsv(const VerifyRun& v);
/// Reads samples.csv into the runs (by protocol name). Throws naming file and line. With
/// `tolerate_torn_tail`, a last line without its newline (a run killed while writing it) is
/// dropped instead.
void ReadSamplesCsv(const std::string& path, std::vector<ProtocolRun>& runs, bool tolerate_torn_tail = false);

/// verify.json, the argmax scenarios and (for a whole, finished run) the explained exceedances.
nlohmann::json WriteResults(const VerifyRun& v, const VerifyOptions& o, const std::string& dir);
void PrintSummary(const nlohmann::json& j, const std::string& dir);

}  // namespace ftc::verify_run
