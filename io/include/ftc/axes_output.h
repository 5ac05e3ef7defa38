#pragma once
// Outputs of a run of agents in R^d (dimension: d > 1, docs/dimensions.md): trajectory.csv
// with one column per axis, and summary.json judged over every axis together.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ftc/design.h"
#include "ftc/metrics.h"
#include "ftc/run_output.h"
#include "ftc/scenario.h"
#include "ftc/simulator.h"

namespace ftc {

/// The column names of trajectory.csv for d axes: t, then for each variable the leader's or
/// every agent's d components, "x0_1,...,x0_d,v0_1,...,x1_1,...,xN_d,v1_1,...,u1_1,...".
std::string AxesTrajectoryHeader(int n, int d);

/// Writes sampled rows of trajectory.csv (flushed, so a crash keeps every row written) and feeds
/// one RunMetrics per axis (MakeRunMetrics of that axis's scenario: its formation offsets).
class AxesTrajectoryWriter : public AxesSink {
 public:
  /// Throws std::runtime_error naming the path when the file cannot be created.
  AxesTrajectoryWriter(const std::string& path, const Scenario& s);

  void OnStep(const std::vector<StepRecord>& axes) override;
  [[nodiscard]] const std::vector<RunMetrics>& axis_metrics() const { return metrics_; }
  /// Every axis judged together: each error the largest over the axes (RunMetrics::Merge).
  [[nodiscard]] RunMetrics Merged() const;
  [[nodiscard]] long long rows() const { return rows_; }
  /// Every axis's metrics judge only `followers` (1..N; the rest were lost: RunMetrics::JudgeOnly).
  void JudgeOnly(const std::vector<int>& followers) {
    for (RunMetrics& m : metrics_) m.JudgeOnly(followers, n_);
  }
  /// The first write error, naming the file and the reason; empty while every row was written.
  [[nodiscard]] const std::string& error() const { return file_.error(); }
  void Close() { file_.Close(); }

 private:
  RowFile file_;
  int n_ = 0;
  long long sample_every_ = 1;
  long long final_k_ = 0;
  long long rows_ = 0;
  std::vector<RunMetrics> metrics_;
  std::string line_;
};

/// summary.json of a run in R^d: BuildSummary's keys judged over every axis together (the
/// bounds are the same on every axis: they depend on the deadlines and the graph, not on u0max
/// or delta_i), plus `dimension`, `axes` (each axis's settling times, steady state and gains)
/// and `formation_offsets` as d-vectors.
nlohmann::json BuildAxesSummary(const Scenario& s, const std::vector<Design>& designs, const AxesTrajectoryWriter& w,
                                const RunStatus& st);

}  // namespace ftc
