#include "ftc/scenario.h"

#include "ftc/modes.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace ftc {

std::string ProtocolName(Protocol p) {
  return EnumName(p);
}
std::string SchemeName(Scheme s) {
  return EnumName(s);
}

long long Scenario::Steps() const {
  return std::llround(simulation.duration / Period());
}
int Scenario::SubSteps() const {
  return static_cast<int>(std::lround(Period() / simulation.dt));
}

Scenario PaperExample() {
  Scenario s;
  s.leader.u_max = 4.0;
  s.graph.n = 5;
  s.graph.edges = {{1, 3, 1.0}, {1, 4, 1.0}, {1, 5, 1.0}, {2, 5, 1.0}};
  s.graph.leader_links = {1.0, 1.0, 0.0, 0.0, 0.0};
  const double x[5] = {-10, -5, 0, 5, 10};
  const double xh[5] = {-5.81, -7.82, 4.57, 9.22, 5.94};
  const double vh[5] = {5.57, -6.42, 4.91, 8.39, -7.87};
  const double phase[5] = {0.1, 0.2, 0.3, 0.4, 0.5};  // 0.1 i, as the scenario file writes it
  for (int i = 0; i < 5; ++i) {
    FollowerSpec f;
    f.x0 = x[i];
    f.xhat0 = xh[i];
    f.vhat0 = vh[i];
    f.disturbance = Signal::Sine(1.0, 40.0, phase[i]);
    f.delta = 1.0;
    s.followers.push_back(f);
  }
  return s;
}

Scenario AxisScenario(const Scenario& s, int a) {
  Scenario out = s;
  out.extra_axes.clear();
  if (a > 0) {
    const AxisSpec& axis = s.extra_axes.at(static_cast<std::size_t>(a - 1));
    out.leader = axis.leader;
    out.followers = axis.followers;
  }
  return out;
}

std::vector<double> FormationOffsets(const Scenario& s) {
  std::vector<double> d;
  bool any = false;
  for (const FollowerSpec& f : s.followers) {
    d.push_back(f.offset);
    any = any || f.offset != 0.0;
  }
  if (!any) d.clear();
  return d;
}

PlausibleLimits PlausibleMagnitudes(const Scenario& s) {
  const double t = s.simulation.duration;
  double scale = 0.0;
  for (int a = 0; a < s.dimension(); ++a) {  // the largest over the axes (docs/dimensions.md)
    const LeaderSpec& l = a == 0 ? s.leader : s.extra_axes[static_cast<std::size_t>(a - 1)].leader;
    const std::vector<FollowerSpec>& fs =
        a == 0 ? s.followers : s.extra_axes[static_cast<std::size_t>(a - 1)].followers;
    const double u = l.u_max.value_or(SupAbs(l.input));
    scale = std::max(scale, std::fabs(l.x0) + std::fabs(l.v0) * t + 0.5 * u * t * t);
    scale = std::max(scale, std::fabs(l.v0) + u * t);
    for (const auto& f : fs) {
      for (double v : {f.x0, f.v0, f.xhat0, f.vhat0}) scale = std::max(scale, std::fabs(v));
      scale = std::max(scale, std::fabs(l.x0) + std::fabs(f.offset));
    }
  }
  constexpr double kLimit = 1e12;  // metrics.h kDivergenceLimit: beyond it a run has diverged anyway
  return {std::min(kLimit, 1e6 * (1.0 + scale)), std::min(kLimit, 1e9 * (1.0 + scale)), s.dimension()};
}

namespace {
class Checker {
 public:
  void Positive(double v, const std::string& field) {
    if (!(std::isfinite(v) && v > 0.0)) Add(field, "must be a finite number > 0", v);
  }
  void NonNegative(double v, const std::string& field) {
    if (!(std::isfinite(v) && v >= 0.0)) Add(field, "must be a finite number >= 0", v);
  }
  void Finite(double v, const std::string& field) {
    if (!std::isfinite(v)) Add(field, "must be a finite number", v);
  }
  void Add(const std::string& field, const std::string& what, double v) {
    std::ostringstream o;
    o << field << ": " << what << " (got " << v << ")";
    errors.push_back(o.str());
  }
  void Pqk(const PqkParams& r, const std::string& field) {
    Positive(r.alpha, field + ".alpha");
    Positive(r.beta, field + ".beta");
    Positive(r.p, field + ".p");
    Positive(r.q, field + ".q");
    Positive(r.k, field + ".k");
  }
  std::vector<std::string> errors;
};

/// One axis's states, signals and bounds; `a` >= 0 names the axis's entry of each d-vector
/// ("leader.x[2]"), -1 the scalar key of d = 1 ("leader.x").
void CheckAxis(Checker& c, const LeaderSpec& leader, const std::vector<FollowerSpec>& followers, int a) {
  const auto key = [a](const std::string& k) { return a < 0 ? k : k + "[" + std::to_string(a + 1) + "]"; };
  c.Finite(leader.x0, key("leader.x"));
  c.Finite(leader.v0, key("leader.v"));
  for (const auto& e : ValidateSignal(leader.input, key("leader.input"))) c.errors.push_back(e);
  if (leader.u_max) c.NonNegative(*leader.u_max, key("leader.u_max"));
  for (std::size_t i = 0; i < followers.size(); ++i) {
    const std::string f = "followers[" + std::to_string(i + 1) + "]";
    const FollowerSpec& fs = followers[i];
    c.Finite(fs.x0, key(f + ".x"));
    c.Finite(fs.v0, key(f + ".v"));
    c.Finite(fs.xhat0, key(f + ".xhat"));
    c.Finite(fs.vhat0, key(f + ".vhat"));
    c.Finite(fs.offset, key(f + ".offset"));
    for (const auto& e : ValidateSignal(fs.disturbance, key(f + ".disturbance"))) c.errors.push_back(e);
    if (fs.delta) c.NonNegative(*fs.delta, key(f + ".delta"));
  }
}
}  // namespace

std::string FileNameProblem(const std::string& name) {
  // The name becomes part of a directory name (ftc-runs/MODE-NAME-...): it must not leave the
  // output folder, hide the directory or carry what a terminal or shell would interpret.
  if (name.empty() || name.size() > kMaxNameLength)
    return "must be 1 to " + std::to_string(kMaxNameLength) + " characters (got " + std::to_string(name.size()) + ")";
  if (name.front() == '.') return "must not start with '.' (got '" + name + "')";
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (std::isalnum(u) == 0 && ch != '.' && ch != '_' && ch != '-') {
      char code[8];
      std::snprintf(code, sizeof code, "0x%02x", u);
      return std::string("may hold letters, digits, '.', '_' and '-' only (found ") +
             (u >= 0x20 && u < 0x7f ? "'" + std::string(1, ch) + "'" : code) + ")";
    }
  }
  return "";
}

std::vector<std::string> ValidateScenario(const Scenario& s) {
  Checker c;
  if (s.graph.n > kMaxFollowers || static_cast<long long>(s.followers.size()) > kMaxFollowers) {
    c.errors.push_back("followers: at most " + std::to_string(kMaxFollowers) + " followers are supported (got " +
                       std::to_string(std::max<long long>(s.graph.n, static_cast<long long>(s.followers.size()))) +
                       ")");
    return c.errors;
  }
  if (const std::string why = FileNameProblem(s.name); !why.empty()) c.errors.push_back("name: " + why);
  for (const auto& e : ValidateGraph(s.graph)) c.errors.push_back(e);
  if (static_cast<int>(s.followers.size()) != s.graph.n) {
    c.errors.push_back("followers: " + std::to_string(s.followers.size()) +
                       " followers given but the graph has N = " + std::to_string(s.graph.n));
  }
  if (s.dimension() > kMaxDimension) {
    c.errors.push_back("dimension: at most " + std::to_string(kMaxDimension) + " (got " +
                       std::to_string(s.dimension()) + ")");
  }
  for (int a = 0; a < s.dimension(); ++a) {
    const Scenario axis = AxisScenario(s, a);
    if (a > 0 && axis.followers.size() != s.followers.size()) {
      c.errors.push_back("followers: axis " + std::to_string(a + 1) + " has " + std::to_string(axis.followers.size()) +
                         " followers, axis 1 has " + std::to_string(s.followers.size()));
      continue;
    }
    CheckAxis(c, axis.leader, axis.followers, s.dimension() > 1 ? a : -1);
  }
  c.Pqk(s.observer.rho, "observer");
  c.Positive(s.observer.deadline_velocity, "observer.deadline_velocity");
  c.Positive(s.observer.deadline_position, "observer.deadline_position");
  c.NonNegative(s.observer.zeta_x, "observer.zeta_x");
  if (s.observer.kappa_x) c.Positive(*s.observer.kappa_x, "observer.kappa_x");
  if (s.observer.kappa_v) c.Positive(*s.observer.kappa_v, "observer.kappa_v");
  if (s.observer.zeta_v) c.NonNegative(*s.observer.zeta_v, "observer.zeta_v");
  c.Positive(s.controller.alpha1, "controller.alpha1");
  c.Positive(s.controller.beta1, "controller.beta1");
  c.Pqk(s.controller.rho2, "controller");
  c.Positive(s.controller.that_c1, "controller.T1");
  c.Positive(s.controller.that_c2, "controller.T2");
  if (s.controller.zeta) c.NonNegative(*s.controller.zeta, "controller.zeta");
  c.NonNegative(s.controller.start, "controller.start");
  const char* names[3] = {"1", "2", "3"};
  for (int i = 0; i < 3; ++i) {
    c.Positive(s.non_autonomous.alpha_hat[i], std::string("non_autonomous.alpha_hat[") + names[i] + "]");
    c.Positive(s.non_autonomous.horizon[i], std::string("non_autonomous.T[") + names[i] + "]");
  }
  if (s.non_autonomous.tc3) c.Positive(*s.non_autonomous.tc3, "non_autonomous.Tc3");
  c.NonNegative(s.non_autonomous.t0, "non_autonomous.t0");
  const SimulationSpec& sim = s.simulation;
  c.Positive(sim.dt, "simulation.dt");
  c.Positive(sim.duration, "simulation.duration");
  c.Positive(sim.tolerance, "simulation.tolerance");
  if (sim.tolerance_observer_velocity)
    c.Positive(*sim.tolerance_observer_velocity, "simulation.tolerances.observer_velocity");
  if (sim.tolerance_observer_position)
    c.Positive(*sim.tolerance_observer_position, "simulation.tolerances.observer_position");
  if (sim.tolerance_tracking) c.Positive(*sim.tolerance_tracking, "simulation.tolerances.tracking");
  c.Positive(sim.sample_period, "simulation.sample_period");
  if (sim.period) c.Positive(*sim.period, "simulation.period");
  if (sim.steady_from) c.NonNegative(*sim.steady_from, "simulation.steady_from");
  if (c.errors.empty()) {
    const double h = s.Period();
    if (h < sim.dt * (1.0 - 1e-9)) c.Add("simulation.period", "must be >= simulation.dt", h);
    const double ratio = h / sim.dt;
    if (std::fabs(ratio - std::round(ratio)) > 1e-6 * ratio)
      c.Add("simulation.period", "must be a whole multiple of simulation.dt", h);
    if (sim.duration < h) c.Add("simulation.duration", "must be at least one period", sim.duration);
    if (s.Steps() > 2'000'000'000LL)
      c.Add("simulation.duration", "gives more than 2e9 periods; raise the period", sim.duration);
    if (sim.steady_from && *sim.steady_from >= sim.duration)
      c.Add("simulation.steady_from", "must be before simulation.duration", *sim.steady_from);
  }
  return c.errors;
}

}  // namespace ftc
