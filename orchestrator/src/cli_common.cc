#include "ftc/cli_common.h"

#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "ftc/scenario_yaml.h"

namespace ftc {

Scenario LoadWithOverrides(const std::string& path, const Overrides& o) {
  Scenario s = path.empty() ? DefaultScenario() : LoadScenarioFile(path);
  std::vector<std::string> errors;
  if (o.protocol) s.protocol = *o.protocol;
  if (o.scheme) s.simulation.scheme = *o.scheme;
  if (o.dt) s.simulation.dt = *o.dt;
  if (o.period) s.simulation.period = *o.period;
  if (o.dt && !o.period && s.simulation.period && *s.simulation.period < *o.dt) s.simulation.period.reset();
  if (o.duration) s.simulation.duration = *o.duration;
  if (o.tolerance) {
    s.simulation.tolerance = *o.tolerance;
    s.simulation.tolerance_observer_velocity.reset();
    s.simulation.tolerance_observer_position.reset();
    s.simulation.tolerance_tracking.reset();
  }
  if (o.steady_from) s.simulation.steady_from = *o.steady_from;
  if (!errors.empty()) throw ScenarioError(errors);
  auto v = ValidateScenario(s);
  if (!v.empty()) {
    for (auto& e : v) e = "after command-line overrides: " + e;
    throw ScenarioError(v);
  }
  return s;
}

std::string PrepareOutputDir(const std::string& dir, const std::string& mode, const Scenario& s) {
  std::string out = dir;
  if (out.empty()) {
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    out = "ftc-runs/" + mode + "-" + s.name + "-" + ProtocolName(s.protocol) + "-" + stamp;
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw std::runtime_error("--out: cannot create directory " + out + ": " + ec.message());
  return out;
}

std::string ExecutableDir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string path(buf, static_cast<std::size_t>(n));
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string DataDir() {
  return std::filesystem::weakly_canonical(ExecutableDir() + "/" + FTC_DATADIR_FROM_BIN).string();
}

}  // namespace ftc
