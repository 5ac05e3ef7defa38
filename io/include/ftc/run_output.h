#pragma once
// What a run writes: trajectory.csv (sampled) and summary.json (metrics, gains, conditions,
// bounds). Shared by `ftc simulate` and `ftc run` so both write the same files.
//
// trajectory.csv: header t,x0,v0,x1..xN,v1..vN,xhat1..xhatN,vhat1..vhatN,u1..uN; one row every
// `sample_every` periods plus the final period; numbers at 17 significant digits (exact
// round trip). Rows are flushed as they are written, so a crash keeps what was recorded.
// summary.json is written first as partial ("run did not finish") and replaced atomically
// (write + rename) when the run ends.

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "ftc/design.h"
#include "ftc/metrics.h"
#include "ftc/scenario.h"
#include "ftc/simulator.h"

namespace ftc {

/// RunMetrics configured from the scenario (tolerances, steady-state window).
RunMetrics MakeRunMetrics(const Scenario& s);

/// A text file written line by line and flushed after each, so that a crash keeps every line
/// written; the first error (naming the file and the reason, "No space left on device") is
/// kept and every later line is dropped. A file cut short by an error is renamed PATH.partial
/// when it is closed, so nothing cut short carries the name of a result, and error() says how
/// many lines were whole before it.
class RowFile {
 public:
  /// Throws std::runtime_error naming the path when the file cannot be created.
  explicit RowFile(const std::string& path);
  ~RowFile();
  RowFile(const RowFile&) = delete;
  RowFile& operator=(const RowFile&) = delete;
  void Put(const std::string& text);
  void Close();
  /// The first write error; empty while every line was written.
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string error_;
  long long lines_ = 0;  ///< lines written whole
};

/// Writes sampled rows of trajectory.csv and feeds the metrics with every period.
class TrajectoryWriter : public StepSink {
 public:
  /// Throws std::runtime_error naming the path when the file cannot be created.
  TrajectoryWriter(const std::string& path, const Scenario& s);

  void OnStep(const StepRecord& r) override;
  [[nodiscard]] const RunMetrics& metrics() const { return metrics_; }
  /// Before the first row: the metrics judge only these followers (the others were lost).
  void JudgeOnly(const std::vector<int>& followers) { metrics_.JudgeOnly(followers, n_); }
  [[nodiscard]] long long rows() const { return rows_; }
  [[nodiscard]] long long last_period() const { return last_k_; }
  /// The first write error, naming the file and the reason ("No space left on device"); empty
  /// while every row was written.
  [[nodiscard]] const std::string& error() const { return file_.error(); }
  void Close() { file_.Close(); }

 private:
  RowFile file_;
  int n_ = 0;
  long long sample_every_ = 1;
  long long final_k_ = 0;
  long long rows_ = 0;
  long long last_k_ = -1;
  RunMetrics metrics_;
  std::string line_;
};

/// Number of periods between trajectory rows: max(1, round(sample_period / h)).
long long SampleEvery(const Scenario& s);

struct RunStatus {
  std::string mode;  ///< "simulate", "lockstep", "realtime"
  bool completed = false;
  std::string reason;  ///< why it stopped early; empty when completed
  double wall_seconds = 0.0;
  long long periods = 0;  ///< periods recorded
};

/// Writes the "still running" summary (PartialPlaceholder) padded to kSummaryReserve bytes, so
/// that OverwriteSummaryInPlace can replace it when the disk is full later.
inline constexpr std::size_t kSummaryReserve = 4096;
void WritePlaceholderSummary(const std::string& path, const std::string& mode);
/// Replaces `path` in place, without new blocks: `j` compact, padded with spaces to the file's
/// size. For when the disk filled before the full summary could be written. Returns "" or why not.
std::string OverwriteSummaryInPlace(const std::string& path, const nlohmann::json& j);

/// summary.json content.
nlohmann::json BuildSummary(const Scenario& s, const Design& d, const RunMetrics& m, const RunStatus& st);

/// Writes `text` to `path`. Returns "" when every byte reached the file, else "cannot write
/// PATH: reason" (e.g. "No space left on device"), and the half-written file is removed.
std::string WriteTextFile(const std::string& path, const std::string& text);

/// Writes JSON to path atomically (path.tmp + rename). Throws std::runtime_error on failure.
void WriteJsonAtomic(const std::string& path, const nlohmann::json& j);

/// The placeholder written when a run starts.
nlohmann::json PartialPlaceholder(const std::string& mode);

/// A terminal table like the paper's Table 1 (settling, bound, slack) for the summary.
std::string FormatSettlingTable(const nlohmann::json& summary);

/// Gains, theorem conditions and bounds as text (`ftc design`).
std::string FormatDesign(const Scenario& s, const Design& d, const GraphModel& g);

}  // namespace ftc
