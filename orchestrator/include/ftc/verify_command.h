#pragma once
// `ftc verify`: Monte-Carlo measurement of the settling times against the bounds over a
// distribution of initial conditions (core/include/ftc/verify.h, docs/verify.md).
//
// Outputs in DIR: verify.json (per protocol and settling time: worst, bound, worst/bound,
// quantiles, the argmax's replayable scenario), samples.csv (every sample), scenario.yaml (the
// scenario verified), argmax-PROTOCOL-METRIC.yaml, and exceed-PROTOCOL-METRIC-J.yaml for the
// samples that exceeded a bound, each explained in verify.json. While it runs, samples.csv grows
// a chunk at a time and checkpoint.json holds what `--resume DIR` needs to continue it.

#include <cstdint>
#include <string>
#include <vector>

#include "ftc/modes.h"
#include "ftc/scenario.h"
#include "ftc/verify.h"

namespace ftc {

struct VerifyOptions {
  std::string out;               ///< output directory
  std::uint64_t samples = 1000;  ///< N_s per protocol
  SampleDistribution dist;       ///< seed and magnitudes
  int threads = 0;               ///< 0: every core
  VerifyProtocols protocol = VerifyProtocols::kBoth;
  int shard_index = 0, shard_count = 1;  ///< --shard i/n: samples [i N / n, (i + 1) N / n)
  int explain = 3;                       ///< exceeding samples per protocol and metric to explain (rerun finer)
  int search_evals = 0;                  ///< --search: runs per protocol and settling time (0: no search)
  bool quiet = false;
};

/// Parses "i/n" (0 <= i < n); an error message naming the flag, or "".
std::string ParseShard(const std::string& text, int* index, int* count);

/// Runs the samples of the options' shard; writes the outputs. Returns the exit code.
int RunVerify(const Scenario& s, const VerifyOptions& o, std::string* used_dir = nullptr);

/// `ftc verify --resume DIR`: continues a run that a signal or a crash stopped, from its
/// checkpoint.json, scenario.yaml and samples.csv, to the outputs of one uninterrupted run (but
/// for the timing fields). Of the options only threads and quiet apply; the rest are the run's.
int RunVerifyResume(const std::string& dir, const VerifyOptions& o, std::string* used_dir = nullptr);

/// `ftc verify --merge DIR...`: combines the shards' samples into the outputs of one run
/// (identical to it, except the timing fields).
int RunVerifyMerge(const std::vector<std::string>& dirs, const VerifyOptions& o, std::string* used_dir = nullptr);

}  // namespace ftc
