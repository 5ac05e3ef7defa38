#include "ftc/records.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>

#include "ftc/metrics.h"

namespace ftc {

namespace {
constexpr char kMagic[8] = {'F', 'T', 'C', 'R', 'E', 'C', '1', '\0'};
constexpr std::size_t kHeaderSize = 64;
constexpr std::int32_t kCounted = 1;  ///< flags: `written` holds the number of records

struct Header {
  char magic[8];
  std::int32_t kind;
  std::int32_t agent;
  std::int32_t fields;
  std::int32_t flags;
  std::int64_t expected;
  std::int64_t written;  ///< records complete so far (with kCounted): stored after each record
  char pad[kHeaderSize - 40];
};
static_assert(sizeof(Header) == kHeaderSize, "record header is 64 bytes");

std::string Errno() {
  return std::strerror(errno);
}
}  // namespace

RecordWriter::RecordWriter(const std::string& path, RecordKind kind, int agent, int fields, long long expected)
    : path_(path), record_size_(sizeof(std::int64_t) + sizeof(double) * static_cast<std::size_t>(fields)) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create record file " + path + ": " + Errno());
  if (!Map(expected > 0 ? expected : 1)) {
    // No empty file that looks like a record: the error (its process's FAILED status, and
    // the summary through the orchestrator) says what happened.
    ::close(fd_);
    ::unlink(path.c_str());
    throw std::runtime_error(error_);
  }
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.kind = static_cast<std::int32_t>(kind);
  h.agent = agent;
  h.fields = fields;
  h.flags = kCounted;
  h.expected = expected;
  std::memcpy(map_, &h, sizeof h);
}

bool RecordWriter::Map(long long capacity) {
  if (map_ != nullptr) ::munmap(map_, map_size_);
  map_ = nullptr;
  const std::size_t size = kHeaderSize + static_cast<std::size_t>(capacity) * record_size_;
  // Reserve the blocks now: a store into a mapped page that the disk cannot hold is a SIGBUS,
  // not an error code.
  if (const int e = ::posix_fallocate(fd_, 0, static_cast<off_t>(size)); e != 0) {
    error_ = "cannot reserve " + std::to_string(size) + " bytes for record file " + path_ + ": " + std::strerror(e);
    return false;
  }
  void* m = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, 0);
  if (m == MAP_FAILED) {
    error_ = "cannot map record file " + path_ + ": " + Errno();
    return false;
  }
  map_ = static_cast<unsigned char*>(m);
  map_size_ = size;
  capacity_ = capacity;
  return true;
}

RecordWriter::~RecordWriter() {
  if (map_ != nullptr) ::munmap(map_, map_size_);
  // A complete file is exactly its records; a killed writer leaves the reserved size, and the
  // header's count says how many records are whole.
  if (::ftruncate(fd_, static_cast<off_t>(kHeaderSize + static_cast<std::size_t>(count_) * record_size_)) != 0) {
    // Nothing to do: the count in the header still bounds what a reader takes.
  }
  ::close(fd_);
}

bool RecordWriter::Append(long long k, const double* values) {
  if (count_ == capacity_ && !Map(2 * capacity_)) return false;
  unsigned char* r = map_ + kHeaderSize + static_cast<std::size_t>(count_) * record_size_;
  const std::int64_t kk = k;
  std::memcpy(r, &kk, sizeof kk);
  std::memcpy(r + sizeof kk, values, record_size_ - sizeof kk);
  ++count_;
  // The record is in the page cache (it survives the process), then the count that covers it.
  __atomic_store_n(reinterpret_cast<std::int64_t*>(map_ + offsetof(Header, written)), count_, __ATOMIC_RELEASE);
  return true;
}

RecordFile ReadRecordFile(const std::string& path) {
  RecordFile f;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    f.error = "missing record file " + path;
    return f;
  }
  Header h{};
  if (!in.read(reinterpret_cast<char*>(&h), sizeof h)) {
    // Created, but its process could not reserve or write it (a full disk, say): its log and
    // its last status say why.
    f.error = path + " is empty or cut short: its process could not record (see its log)";
    return f;
  }
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) {
    f.error = path + ": not an ftc record file (bad header)";
    return f;
  }
  if (h.fields < 1 || h.fields > 64) {
    f.error = path + ": bad field count " + std::to_string(h.fields);
    return f;
  }
  f.kind = static_cast<RecordKind>(h.kind);
  f.agent = h.agent;
  f.fields = h.fields;
  f.expected = h.expected;
  const long long limit = (h.flags & kCounted) != 0 ? h.written : std::numeric_limits<long long>::max();
  std::vector<char> rec(sizeof(std::int64_t) + sizeof(double) * static_cast<std::size_t>(h.fields));
  while (static_cast<long long>(f.k.size()) < limit && in.read(rec.data(), static_cast<std::streamsize>(rec.size()))) {
    std::int64_t k = 0;
    std::memcpy(&k, rec.data(), sizeof k);
    f.k.push_back(k);
    const std::size_t base = f.values.size();
    f.values.resize(base + static_cast<std::size_t>(h.fields));
    std::memcpy(f.values.data() + base, rec.data() + sizeof k, sizeof(double) * static_cast<std::size_t>(h.fields));
  }
  return f;
}

namespace {
/// Whether a record file holds `per_axis` fields for each of d axes; the problem when not.
std::string FieldsProblem(const RecordFile& f, const std::string& who, int per_axis, int d) {
  if (f.fields == per_axis * d) return "";
  return who + " recorded " + std::to_string(f.fields) + " values per period, but a run in dimension " +
         std::to_string(d) + " records " + std::to_string(per_axis * d) + " (records of another run?)";
}

/// The records of one axis: index [a][i] of every follower's fields.
struct AxisColumns {
  std::vector<double> x, v, xh, vh, u;
  explicit AxisColumns(int n) : x(n), v(n), xh(n), vh(n), u(n) {}
};
}  // namespace

MergeResult MergeAxesRecords(const Scenario& s, const RecordFile& leader, const std::vector<RecordFile>& followers,
                             AxesSink& sink, const RecordFile* plant, const std::vector<int>& lost) {
  MergeResult m;
  const int n = s.n();
  const int d = s.dimension();
  const double h = s.Period();
  m.problem = FieldsProblem(leader, "the leader", kLeaderFields, d);
  for (int i = 0; i < n && m.problem.empty(); ++i)
    m.problem =
        FieldsProblem(followers[static_cast<std::size_t>(i)], "follower " + std::to_string(i + 1), kFollowerFields, d);
  if (m.problem.empty() && plant != nullptr) m.problem = FieldsProblem(*plant, "the plant", 2 + 2 * n, d);
  if (!m.problem.empty()) return m;
  std::vector<AxisColumns> cols(static_cast<std::size_t>(d), AxisColumns(n));
  std::vector<StepRecord> recs(static_cast<std::size_t>(d));
  std::vector<char> may_end(static_cast<std::size_t>(n), 0);
  for (int i : lost) {
    if (i >= 1 && i <= n) may_end[static_cast<std::size_t>(i - 1)] = 1;
  }
  std::unique_ptr<bool[]> present(new bool[static_cast<std::size_t>(n)]);
  std::fill(present.get(), present.get() + n, true);
  const long long expected = s.Steps() + 1;
  for (long long k = 0; k < expected; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (kk >= leader.k.size() || leader.k[kk] != k) {
      m.problem = "the leader recorded periods 0.." + std::to_string(static_cast<long long>(leader.k.size()) - 1);
      return m;
    }
    for (int i = 0; i < n; ++i) {
      const RecordFile& f = followers[static_cast<std::size_t>(i)];
      if (may_end[static_cast<std::size_t>(i)] && (!present[i] || kk >= f.k.size() || f.k[kk] != k)) {
        present[i] = false;  // lost: absent from here to the end
        continue;
      }
      if (kk >= f.k.size() || f.k[kk] != k) {
        m.problem = "follower " + std::to_string(i + 1) + " recorded periods 0.." +
                    std::to_string(static_cast<long long>(f.k.size()) - 1);
        return m;
      }
      for (int a = 0; a < d; ++a) {  // axis a's block of fields (the header of this file)
        const double* r = &f.values[(kk * static_cast<std::size_t>(d) + static_cast<std::size_t>(a)) * kFollowerFields];
        AxisColumns& c = cols[static_cast<std::size_t>(a)];
        c.x[i] = r[0];
        c.v[i] = r[1];
        c.xh[i] = r[2];
        c.vh[i] = r[3];
        c.u[i] = r[4];
      }
    }
    if (plant != nullptr && (kk >= plant->k.size() || plant->k[kk] != k)) {
      m.problem = "the plant recorded periods 0.." + std::to_string(static_cast<long long>(plant->k.size()) - 1);
      return m;
    }
    for (int a = 0; a < d; ++a) {
      const auto ax = static_cast<std::size_t>(a);
      AxisColumns& c = cols[ax];
      const double* l = &leader.values[(kk * static_cast<std::size_t>(d) + ax) * kLeaderFields];
      StepRecord& rec = recs[ax];
      rec = {k,           static_cast<double>(k) * h,
             l[0],        l[1],
             l[2],        n,
             c.x.data(),  c.v.data(),
             c.xh.data(), c.vh.data(),
             c.u.data(),  lost.empty() ? nullptr : present.get()};
      if (plant != nullptr) {  // real time: positions and velocities are the plant's true states
        const std::size_t block = 2 + 2 * static_cast<std::size_t>(n);
        const double* p = &plant->values[(kk * static_cast<std::size_t>(d) + ax) * block];
        rec.x0 = p[0];
        rec.v0 = p[1];
        for (int i = 0; i < n; ++i) {
          c.x[i] = p[2 + i];
          c.v[i] = p[2 + n + i];
        }
      }
      if (auto why = FindDivergence(rec)) {
        m.problem = *why + (d > 1 ? " (axis " + std::to_string(a + 1) + ")" : "");
        return m;
      }
    }
    sink.OnStep(recs);
    ++m.periods;
  }
  return m;
}

namespace {
/// A scalar sink seen as a sink of one axis.
class OneAxis : public AxesSink {
 public:
  explicit OneAxis(StepSink& sink) : sink_(sink) {}
  void OnStep(const std::vector<StepRecord>& axes) override { sink_.OnStep(axes.front()); }

 private:
  StepSink& sink_;
};
}  // namespace

MergeResult MergeRecords(const Scenario& s, const RecordFile& leader, const std::vector<RecordFile>& followers,
                         StepSink& sink, const RecordFile* plant, const std::vector<int>& lost) {
  OneAxis axes(sink);
  return MergeAxesRecords(s, leader, followers, axes, plant, lost);
}

}  // namespace ftc
