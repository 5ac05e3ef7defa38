#include "ftc/verify_mpi.h"

#include <cmath>
#include <cstdlib>

#ifdef FTC_WITH_MPI
#include <mpi.h>
#endif

namespace ftc {

namespace {

constexpr int kFields = 8;      ///< doubles per outcome on the wire
constexpr double kNone = -1.0;  ///< a settling time that is not (times are >= 0)

double Wire(const std::optional<double>& t) {
  return t.value_or(kNone);
}
std::optional<double> Unwire(double v) {
  if (v == kNone) return std::nullopt;
  return v;
}

}  // namespace

#ifdef FTC_WITH_MPI

VerifyRanks::VerifyRanks() {
  // Only under mpirun: a plain `ftc verify` must not need an MPI runtime.
  if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr && std::getenv("PMI_SIZE") == nullptr) return;
  int done = 0;
  MPI_Initialized(&done);
  if (done == 0) MPI_Init(nullptr, nullptr);
  initialised_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

VerifyRanks::~VerifyRanks() {
  if (initialised_) MPI_Finalize();
}

std::vector<SampleOutcome> VerifyRanks::Gather(const std::vector<SampleOutcome>& mine) const {
  if (size_ == 1) return mine;
  // Indices travel as doubles: exact below 2^53.
  std::vector<double> send;
  send.reserve(mine.size() * kFields);
  for (const SampleOutcome& o : mine) {
    send.insert(send.end(),
                {static_cast<double>(o.index), o.magnitude, o.scheme == Scheme::kImplicit ? 1.0 : 0.0,
                 static_cast<double>(o.euler_diverged), static_cast<double>(o.result.diverged_period),
                 Wire(o.result.observer_velocity), Wire(o.result.observer_position), Wire(o.result.tracking)});
  }
  const int count = static_cast<int>(send.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<double> all;
  if (rank_ == 0) {
    int total = 0;
    for (int r = 0; r < size_; ++r) {
      displs[static_cast<std::size_t>(r)] = total;
      total += counts[static_cast<std::size_t>(r)];
    }
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(send.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  std::vector<SampleOutcome> out;
  for (std::size_t at = 0; at + kFields <= all.size(); at += kFields) {
    SampleOutcome o;
    o.index = static_cast<std::uint64_t>(all[at]);
    o.magnitude = all[at + 1];
    o.scheme = all[at + 2] == 1.0 ? Scheme::kImplicit : Scheme::kEuler;
    o.euler_diverged = static_cast<long long>(all[at + 3]);
    o.result.diverged_period = static_cast<long long>(all[at + 4]);
    o.result.observer_velocity = Unwire(all[at + 5]);
    o.result.observer_position = Unwire(all[at + 6]);
    o.result.tracking = Unwire(all[at + 7]);
    out.push_back(o);
  }
  return out;
}

long long VerifyRanks::Sum(long long mine) const {
  if (size_ == 1) return mine;
  long long total = 0;
  MPI_Reduce(&mine, &total, 1, MPI_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  return total;
}

int VerifyRanks::Broadcast(int status) const {
  if (size_ > 1) MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return status;
}

#else

VerifyRanks::VerifyRanks() = default;
VerifyRanks::~VerifyRanks() = default;
std::vector<SampleOutcome> VerifyRanks::Gather(const std::vector<SampleOutcome>& mine) const {
  return mine;
}
long long VerifyRanks::Sum(long long mine) const {
  return mine;
}
int VerifyRanks::Broadcast(int status) const {
  return status;
}

#endif

}  // namespace ftc
