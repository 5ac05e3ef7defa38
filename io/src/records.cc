#include "ftc/records.h"

#include <cstring>
#include <fstream>
#include <stdexcept>

#include "ftc/metrics.h"

namespace ftc {

namespace {
constexpr char kMagic[8] = {'F', 'T', 'C', 'R', 'E', 'C', '1', '\0'};
constexpr std::size_t kHeaderSize = 64;

struct Header {
  char magic[8];
  std::int32_t kind;
  std::int32_t agent;
  std::int32_t fields;
  std::int32_t reserved;
  std::int64_t expected;
  char pad[kHeaderSize - 32];
};
static_assert(sizeof(Header) == kHeaderSize, "record header is 64 bytes");
}  // namespace

RecordWriter::RecordWriter(const std::string& path, RecordKind kind, int agent, int fields, long long expected)
    : fields_(fields) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot create record file " + path);
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.kind = static_cast<std::int32_t>(kind);
  h.agent = agent;
  h.fields = fields;
  h.expected = expected;
  if (std::fwrite(&h, sizeof h, 1, file_) != 1 || std::fflush(file_) != 0)
    throw std::runtime_error("cannot write record file " + path);
  buffer_.resize(sizeof(std::int64_t) + sizeof(double) * static_cast<std::size_t>(fields));
}

RecordWriter::~RecordWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

bool RecordWriter::Append(long long k, const double* values) {
  const std::int64_t kk = k;
  std::memcpy(buffer_.data(), &kk, sizeof kk);
  std::memcpy(buffer_.data() + sizeof kk, values, sizeof(double) * static_cast<std::size_t>(fields_));
  return std::fwrite(buffer_.data(), buffer_.size(), 1, file_) == 1 && std::fflush(file_) == 0;
}

RecordFile ReadRecordFile(const std::string& path) {
  RecordFile f;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    f.error = "missing record file " + path;
    return f;
  }
  Header h{};
  if (!in.read(reinterpret_cast<char*>(&h), sizeof h) || std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) {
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
  std::vector<char> rec(sizeof(std::int64_t) + sizeof(double) * static_cast<std::size_t>(h.fields));
  while (in.read(rec.data(), static_cast<std::streamsize>(rec.size()))) {
    std::int64_t k = 0;
    std::memcpy(&k, rec.data(), sizeof k);
    f.k.push_back(k);
    const std::size_t base = f.values.size();
    f.values.resize(base + static_cast<std::size_t>(h.fields));
    std::memcpy(f.values.data() + base, rec.data() + sizeof k, sizeof(double) * static_cast<std::size_t>(h.fields));
  }
  return f;
}

MergeResult MergeRecords(const Scenario& s, const RecordFile& leader, const std::vector<RecordFile>& followers,
                         StepSink& sink, const RecordFile* plant) {
  MergeResult m;
  const int n = s.n();
  const double h = s.Period();
  std::vector<double> x(n), v(n), xh(n), vh(n), u(n);
  const long long expected = s.Steps() + 1;
  for (long long k = 0; k < expected; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (kk >= leader.k.size() || leader.k[kk] != k) {
      m.problem = "the leader recorded periods 0.." + std::to_string(static_cast<long long>(leader.k.size()) - 1);
      return m;
    }
    for (int i = 0; i < n; ++i) {
      const RecordFile& f = followers[static_cast<std::size_t>(i)];
      if (kk >= f.k.size() || f.k[kk] != k) {
        m.problem = "follower " + std::to_string(i + 1) + " recorded periods 0.." +
                    std::to_string(static_cast<long long>(f.k.size()) - 1);
        return m;
      }
      const double* r = &f.values[kk * kFollowerFields];
      x[i] = r[0];
      v[i] = r[1];
      xh[i] = r[2];
      vh[i] = r[3];
      u[i] = r[4];
    }
    const double* l = &leader.values[kk * kLeaderFields];
    StepRecord rec{k,       static_cast<double>(k) * h, l[0], l[1], l[2], n, x.data(), v.data(), xh.data(), vh.data(),
                   u.data()};
    if (plant != nullptr) {
      if (kk >= plant->k.size() || plant->k[kk] != k) {
        m.problem = "the plant recorded periods 0.." + std::to_string(static_cast<long long>(plant->k.size()) - 1);
        return m;
      }
      const double* p = &plant->values[kk * static_cast<std::size_t>(plant->fields)];
      rec.x0 = p[0];
      rec.v0 = p[1];
      for (int i = 0; i < n; ++i) {
        x[i] = p[2 + i];
        v[i] = p[2 + n + i];
      }
    }
    if (auto why = FindDivergence(rec)) {
      m.problem = *why;
      return m;
    }
    sink.OnStep(rec);
    ++m.periods;
  }
  return m;
}

}  // namespace ftc
