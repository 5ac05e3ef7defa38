#include "ftc/metrics.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ftc {

StepErrors ComputeErrors(const StepRecord& r, const std::vector<bool>& judged, const std::vector<double>& offsets) {
  StepErrors e;
  for (int i = 0; i < r.n; ++i) {
    if (!r.Present(i) || (!judged.empty() && !judged[static_cast<std::size_t>(i)])) continue;
    e.observer_velocity = std::max(e.observer_velocity, std::fabs(r.vhat[i] - r.v0));
    e.observer_position = std::max(e.observer_position, std::fabs(r.xhat[i] - r.x0));
    const double d = offsets.empty() ? 0.0 : offsets[static_cast<std::size_t>(i)];
    e.position = std::max(e.position, std::fabs(r.x[i] - d - r.x0));
    e.velocity = std::max(e.velocity, std::fabs(r.v[i] - r.v0));
  }
  e.tracking = std::max(e.position, e.velocity);
  return e;
}

std::optional<std::string> FindDivergence(const StepRecord& r) {
  auto bad = [](double v) { return !std::isfinite(v) || std::fabs(v) > kDivergenceLimit; };
  auto report = [&](const std::string& agent, const char* what, double v) {
    std::ostringstream o;
    o << "diverged at t = " << r.t << " s (period " << r.k << "): " << agent << " " << what << " = " << v;
    return o.str();
  };
  if (bad(r.x0)) return report("leader", "x", r.x0);
  if (bad(r.v0)) return report("leader", "v", r.v0);
  if (bad(r.u0)) return report("leader", "u", r.u0);
  for (int i = 0; i < r.n; ++i) {
    if (!r.Present(i)) continue;
    const std::string agent = "follower " + std::to_string(i + 1);
    if (bad(r.x[i])) return report(agent, "x", r.x[i]);
    if (bad(r.v[i])) return report(agent, "v", r.v[i]);
    if (bad(r.xhat[i])) return report(agent, "xhat", r.xhat[i]);
    if (bad(r.vhat[i])) return report(agent, "vhat", r.vhat[i]);
    if (bad(r.u[i])) return report(agent, "u", r.u[i]);
  }
  return std::nullopt;
}

void RunMetrics::JudgeOnly(const std::vector<int>& followers, int n) {
  judged_.assign(static_cast<std::size_t>(n), false);
  for (int i : followers) {
    if (i >= 1 && i <= n) judged_[static_cast<std::size_t>(i - 1)] = true;
  }
}

void RunMetrics::Merge(const RunMetrics& o) {
  velocity_.Merge(o.velocity_);
  position_.Merge(o.position_);
  tracking_.Merge(o.tracking_);
  steady_.position = std::max(steady_.position, o.steady_.position);
  steady_.velocity = std::max(steady_.velocity, o.steady_.velocity);
  steady_.position_estimate = std::max(steady_.position_estimate, o.steady_.position_estimate);
  steady_.velocity_estimate = std::max(steady_.velocity_estimate, o.steady_.velocity_estimate);
}

void RunMetrics::Add(const StepRecord& r) {
  const StepErrors e = ComputeErrors(r, judged_, offsets_);
  velocity_.Add(r.k, e.observer_velocity);
  position_.Add(r.k, e.observer_position);
  tracking_.Add(r.k, e.tracking);
  if (r.t >= steady_from_) {
    steady_.position = std::max(steady_.position, e.position);
    steady_.velocity = std::max(steady_.velocity, e.velocity);
    steady_.position_estimate = std::max(steady_.position_estimate, e.observer_position);
    steady_.velocity_estimate = std::max(steady_.velocity_estimate, e.observer_velocity);
    ++steady_.samples;
  }
  ++periods_;
}

}  // namespace ftc
