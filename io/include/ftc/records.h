#pragma once
// Per-process record files of a distributed run: every period an agent appends what it saw
// and computed into a shared mapping of the file, so a crash (even SIGKILL) keeps every period
// already recorded: the pages belong to the kernel's page cache, not to the process, and no
// system call is spent per period. The orchestrator
// merges them into the same StepRecords the in-process simulator produces, and from those
// writes trajectory.csv and summary.json with the same code as `ftc simulate`.
//
// File: a 64-byte header ("FTCREC1", kind, agent, field count, flags, expected periods, records
// written), then fixed records: int64 period k, then `fields` doubles. The writer reserves room
// for the expected periods (growing if needed), stores the count after each record and trims
// the file on close; a reader takes min(count, whole records in the file). A truncated last
// record is ignored.
//   leader   (kind 1): x0, v0, u0
//   follower (kind 2): x_i, v_i, xhat_i, vhat_i, u_i (x_i, v_i: the plant sample it used)
//   plant    (kind 3, real time only): x0, v0, x_1..x_N, v_1..v_N (the true states)
// In R^d (dimension: d, docs/dimensions.md) a record holds these fields once per axis, axis 1
// first: d blocks of 3, 5 or 2 + 2N values.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "ftc/run_output.h"
#include "ftc/scenario.h"
#include "ftc/simulator.h"

namespace ftc {

enum class RecordKind : std::int32_t { kLeader = 1, kFollower = 2, kPlant = 3 };

constexpr int kLeaderFields = 3;
constexpr int kFollowerFields = 5;

class RecordWriter {
 public:
  /// Throws std::runtime_error naming the path.
  RecordWriter(const std::string& path, RecordKind kind, int agent, int fields, long long expected);
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;
  /// Appends one record (it survives a crash of this process once this returns). Returns
  /// false when the file cannot grow (error() says why).
  bool Append(long long k, const double* values);
  const std::string& error() const { return error_; }

 private:
  bool Map(long long capacity);  ///< reserves and maps room for `capacity` records
  std::string path_;
  std::size_t record_size_ = 0;
  int fd_ = -1;
  unsigned char* map_ = nullptr;
  std::size_t map_size_ = 0;
  long long capacity_ = 0;
  long long count_ = 0;
  std::string error_;
};

struct RecordFile {
  RecordKind kind = RecordKind::kFollower;
  int agent = 0;
  int fields = 0;
  long long expected = 0;
  std::vector<long long> k;    ///< period of each record
  std::vector<double> values;  ///< fields per record
  std::string error;           ///< why the file could not be read; empty when fine
};

RecordFile ReadRecordFile(const std::string& path);

struct MergeResult {
  long long periods = 0;  ///< records merged (periods 0..periods-1)
  std::string problem;    ///< why fewer than expected were merged; empty when complete
};

/// Merges the leader's and every follower's records period by period into `sink`, stopping at
/// the first period some agent lacks, or at the first non-finite value (reported).
/// With `plant` (real time), positions and velocities come from the plant's true states.
/// A follower in `lost` (1..N: the run went on without it) may end early: from its first
/// missing period on it is absent (StepRecord::present), and the merge goes on.
/// A file whose field count is not d blocks of its kind's fields is a problem, named.
MergeResult MergeRecords(const Scenario& s, const RecordFile& leader, const std::vector<RecordFile>& followers,
                         StepSink& sink, const RecordFile* plant = nullptr, const std::vector<int>& lost = {});
/// The same for a run in R^d (d = s.dimension()): each period gives `sink` one StepRecord per
/// axis, axis a's from the a-th block of every record (MergeRecords is the case d = 1).
MergeResult MergeAxesRecords(const Scenario& s, const RecordFile& leader, const std::vector<RecordFile>& followers,
                             AxesSink& sink, const RecordFile* plant = nullptr, const std::vector<int>& lost = {});

}  // namespace ftc
