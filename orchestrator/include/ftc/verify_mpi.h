#pragma once
// `mpirun -n K ftc verify ...` (a build with -DFTC_WITH_MPI=ON, Debian's OpenMPI): rank r runs
// the samples of shard r/K, rank 0 gathers every outcome, bit for bit, and writes the outputs of
// one whole run (docs/verify.md). Without MPI, or when not started by mpirun, there is one rank.

#include <cstdint>
#include <vector>

#include "ftc/verify.h"

namespace ftc {

/// MPI_Init when started by mpirun (and built with MPI), MPI_Finalize at the end.
class VerifyRanks {
 public:
  VerifyRanks();
  ~VerifyRanks();
  VerifyRanks(const VerifyRanks&) = delete;
  VerifyRanks& operator=(const VerifyRanks&) = delete;
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }

  /// On rank 0: every rank's outcomes in rank order (rank r's are shard r's, ascending index);
  /// on the others: empty. With one rank: `mine`.
  std::vector<SampleOutcome> Gather(const std::vector<SampleOutcome>& mine) const;
  /// The sum of every rank's value, on rank 0.
  long long Sum(long long mine) const;
  /// Rank 0's status to every rank (an error on rank 0 ends the others the same way).
  int Broadcast(int status) const;

 private:
  bool initialised_ = false;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace ftc
