// samples.csv of `ftc verify`: every sample exactly (17 significant digits), so that a merge or a
// resumed run recomputes the same statistics (verify_run.h).

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "ftc/modes.h"
#include "ftc/run_output.h"
#include "verify_run.h"

namespace ftc::verify_run {

using nlohmann::json;

ProtocolRun Prepare(const Scenario& base, Protocol p) {
  ProtocolRun r;
  r.scenario = base;
  r.scenario.protocol = p;
  r.graph = BuildGraphModel(r.scenario.graph);
  r.design = ComputeDesign(r.scenario, r.graph);
  return r;
}

std::string Num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string Short(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

json JsonOpt(const std::optional<double>& v) {
  if (!v.has_value()) return json(nullptr);
  return json(v.value());
}

void WriteOrThrow(const std::string& path, const std::string& text) {
  if (const std::string err = WriteTextFile(path, text); !err.empty()) throw std::runtime_error(err);
}

// ---- samples.csv: every sample, exactly (17 significant digits), so a merge recomputes the same.

const char* const kCsvHeader =
    "protocol,sample,magnitude,scheme,euler_diverged_period,diverged_period,observer_velocity,observer_position,"
    "tracking";

namespace {

std::string Opt(const std::optional<double>& v) {
  return v ? Num(*v) : "";
}

std::optional<double> ParseOpt(const std::string& f) {
  if (f.empty()) return std::nullopt;
  return std::stod(f);
}

}  // namespace

std::string SamplesCsvRows(const ProtocolRun& r, std::size_t from) {
  std::ostringstream o;
  const std::string p = ProtocolName(r.scenario.protocol);
  for (std::size_t k = from; k < r.outcomes.size(); ++k) {
    const SampleOutcome& s = r.outcomes[k];
    o << p << ',' << s.index << ',' << Num(s.magnitude) << ',' << SchemeName(s.scheme) << ',' << s.euler_diverged << ','
      << s.result.diverged_period << ',' << Opt(s.result.observer_velocity) << ',' << Opt(s.result.observer_position)
      << ',' << Opt(s.result.tracking) << "\n";
  }
  return o.str();
}

std::string SamplesCsv(const VerifyRun& v) {
  std::string text = std::string(kCsvHeader) + "\n";
  for (const ProtocolRun& r : v.runs) text += SamplesCsvRows(r, 0);
  return text;
}

void ReadSamplesCsv(const std::string& path, std::vector<ProtocolRun>& runs, bool tolerate_torn_tail) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  if (!std::getline(in, line) || line != kCsvHeader)
    throw std::runtime_error(path + ":1: not a samples.csv of ftc verify");
  for (int ln = 2; std::getline(in, line); ++ln) {
    if (tolerate_torn_tail && in.eof()) break;  // no newline after it: written in part
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    if (f.size() != 9) throw std::runtime_error(path + ":" + std::to_string(ln) + ": expected 9 fields");
    auto run = std::find_if(runs.begin(), runs.end(),
                            [&](const ProtocolRun& r) { return ProtocolName(r.scenario.protocol) == f[0]; });
    if (run == runs.end()) throw std::runtime_error(path + ":" + std::to_string(ln) + ": unexpected protocol " + f[0]);
    const std::optional<Scheme> scheme = ParseEnum<Scheme>(f[3]);
    if (!scheme)
      throw std::runtime_error(path + ":" + std::to_string(ln) + ": scheme '" + f[3] + "' (" +
                               EnumChoices<Scheme>(" or ") + ")");
    try {
      SampleOutcome s;
      s.index = std::stoull(f[1]);
      s.magnitude = std::stod(f[2]);
      s.scheme = *scheme;
      s.euler_diverged = std::stoll(f[4]);
      s.result.diverged_period = std::stoll(f[5]);
      s.result.observer_velocity = ParseOpt(f[6]);
      s.result.observer_position = ParseOpt(f[7]);
      s.result.tracking = ParseOpt(f[8]);
      run->outcomes.push_back(s);
    } catch (const std::logic_error&) {
      throw std::runtime_error(path + ":" + std::to_string(ln) + ": not a number where one is expected");
    }
  }
}
}  // namespace ftc::verify_run
