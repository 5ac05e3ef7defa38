#include "ftc/link_spec.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "ftc/realtime_step.h"  // kMaxControlLead, AutoControlLead
#include "ftc/scenario_yaml.h"  // ScenarioError

namespace ftc {

namespace {

bool ParseDouble(const std::string& text, double* out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size();
}

/// A duration: "20ms", "500us", "0.02s" or "0.02" (seconds); false if it is none, or negative.
bool ParseDuration(const std::string& text, double* seconds) {
  struct Unit {
    const char* suffix;
    double scale;
  };
  for (const Unit u : {Unit{"ms", 1e-3}, Unit{"us", 1e-6}, Unit{"s", 1.0}}) {
    const std::string suffix = u.suffix;
    if (text.size() > suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0) {
      double v = 0.0;
      if (!ParseDouble(text.substr(0, text.size() - suffix.size()), &v) || !(v >= 0.0) || !std::isfinite(v))
        return false;
      *seconds = v * u.scale;
      return true;
    }
  }
  double v = 0.0;
  if (!ParseDouble(text, &v) || !(v >= 0.0) || !std::isfinite(v)) return false;
  *seconds = v;
  return true;
}

}  // namespace

LinkModel ParseLinkModel(const std::string& spec) {
  LinkModel m;
  std::vector<std::string> errors;
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "loss") {
      const bool percent = !value.empty() && value.back() == '%';
      double v = 0.0;
      if (!ParseDouble(percent ? value.substr(0, value.size() - 1) : value, &v) || !(v >= 0.0)) {
        errors.push_back("--network: loss: expected a fraction in [0, 1) or a percentage, got '" + value + "'");
        continue;
      }
      m.loss = percent ? v / 100.0 : v;
      if (m.loss >= 1.0)
        errors.push_back("--network: loss: " + value + " loses every datagram; it must be below 1 (100%)");
    } else if (key == "seed") {
      char* end = nullptr;
      errno = 0;
      const unsigned long long s = std::strtoull(value.c_str(), &end, 10);
      if (value.empty() || value[0] == '-' || errno != 0 || end != value.c_str() + value.size())
        errors.push_back("--network: seed: expected a non-negative integer, got '" + value + "'");
      else
        m.seed = s;
    } else if (key == "delay" || key == "jitter") {
      double v = 0.0;
      if (!ParseDuration(value, &v)) {
        errors.push_back("--network: " + key + ": expected a duration >= 0 such as 20ms, 500us or 0.02 (s), got '" +
                         value + "'");
        continue;
      }
      (key == "delay" ? m.delay_s : m.jitter_s) = v;
    } else {
      errors.push_back("--network: unknown key '" + key + "' in '" + item + "' (keys: loss, delay, jitter, seed)");
    }
  }
  if (m.jitter_s > m.delay_s)
    errors.push_back("--network: jitter exceeds delay (" + FormatLinkModel(m) +
                     "): a datagram is delayed by delay +- jitter, uniform, and never by less than 0");
  if (!errors.empty()) throw ScenarioError(errors);
  return m;
}

std::string FormatLinkModel(const LinkModel& m) {
  std::ostringstream out;
  out.precision(17);
  out << "loss=" << m.loss << ",seed=" << m.seed;
  if (!m.Delayless()) out << ",delay=" << m.delay_s << ",jitter=" << m.jitter_s;
  return out.str();
}

std::string ControlLeadError(const std::string& text) {
  if (text == "auto") return "";
  char* end = nullptr;
  errno = 0;
  const long d = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || errno != 0 || end != text.c_str() + text.size() || d < 0 || d > realtime::kMaxControlLead)
    return "must be auto or a whole number of periods from 0 to " + std::to_string(realtime::kMaxControlLead) +
           ", got '" + text + "'";
  return "";
}

std::optional<int> ParseControlLead(const std::string& text) {
  if (const std::string why = ControlLeadError(text); !why.empty()) throw ScenarioError({"--control-lead: " + why});
  if (text == "auto") return std::nullopt;
  return static_cast<int>(std::strtol(text.c_str(), nullptr, 10));
}

int ControlLeadFor(std::optional<int> given, const std::string& network, double h) {
  if (given) return *given;
  if (network.empty()) return 0;
  const LinkModel m = ParseLinkModel(network);
  return realtime::AutoControlLead(m.delay_s + m.jitter_s, h);
}

}  // namespace ftc
