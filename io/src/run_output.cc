#include "ftc/run_output.h"

#include "ftc/modes.h"
#include "ftc/time_varying_gain.h"

#include <cerrno>
#include <cstring>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ftc {

RunMetrics MakeRunMetrics(const Scenario& s) {
  const SimulationSpec& sim = s.simulation;
  RunMetrics m(sim.tolerance_observer_velocity.value_or(sim.tolerance),
               sim.tolerance_observer_position.value_or(sim.tolerance), sim.tolerance_tracking.value_or(sim.tolerance),
               sim.steady_from.value_or(sim.duration * 5.0 / 6.0));
  m.Offsets(FormationOffsets(s));
  return m;
}

long long SampleEvery(const Scenario& s) {
  return std::max(1LL, std::llround(s.simulation.sample_period / s.Period()));
}

namespace {
void AppendNumber(std::string& line, double v) {
  char buf[32];
  const int len = std::snprintf(buf, sizeof buf, "%.17g", v);
  line.push_back(',');
  line.append(buf, static_cast<std::size_t>(len));
}
}  // namespace

RowFile::RowFile(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "w")) {
  if (file_ == nullptr) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
}

RowFile::~RowFile() {
  Close();
}

void RowFile::Put(const std::string& text) {
  if (!error_.empty()) return;  // the first error is the one to report
  if (std::fputs(text.c_str(), file_) < 0 || std::fflush(file_) != 0) {
    error_ = "writing " + path_ + ": " + std::strerror(errno);
    return;
  }
  ++lines_;
}

void RowFile::Close() {
  if (file_ == nullptr) return;
  if (std::fclose(file_) != 0 && error_.empty()) error_ = "closing " + path_ + ": " + std::strerror(errno);
  file_ = nullptr;
  if (error_.empty()) return;
  const std::string partial = path_ + ".partial";
  if (std::rename(path_.c_str(), partial.c_str()) == 0) {
    error_ += " (" + std::to_string(lines_) + " whole lines, the header included, are kept as " + partial + ")";
  } else {
    error_ += " (and it could not be renamed " + partial + ": " + std::strerror(errno) + "; it is cut short)";
  }
}

TrajectoryWriter::TrajectoryWriter(const std::string& path, const Scenario& s)
    : file_(path), n_(s.n()), sample_every_(SampleEvery(s)), final_k_(s.Steps()), metrics_(MakeRunMetrics(s)) {
  std::string header = "t,x0,v0";
  const char* groups[5] = {"x", "v", "xhat", "vhat", "u"};
  for (const char* g : groups) {
    for (int i = 1; i <= n_; ++i) header += std::string(",") + g + std::to_string(i);
  }
  header += "\n";
  file_.Put(header);
}

void TrajectoryWriter::OnStep(const StepRecord& r) {
  metrics_.Add(r);
  last_k_ = r.k;
  if (r.k % sample_every_ != 0 && r.k != final_k_) return;
  line_.clear();
  char buf[32];
  const int len = std::snprintf(buf, sizeof buf, "%.17g", r.t);
  line_.append(buf, static_cast<std::size_t>(len));
  AppendNumber(line_, r.x0);
  AppendNumber(line_, r.v0);
  const double* groups[5] = {r.x, r.v, r.xhat, r.vhat, r.u};
  for (const double* g : groups) {
    for (int i = 0; i < n_; ++i) {
      if (r.Present(i))
        AppendNumber(line_, g[i]);
      else
        line_ += ",nan";  // a lost follower: no data (numpy and pandas read it as missing)
    }
  }
  line_.push_back('\n');
  file_.Put(line_);  // flushed: a crash keeps every row already written
  ++rows_;
}

namespace {
nlohmann::json OptTime(const std::optional<double>& t) {
  return t ? nlohmann::json(*t) : nlohmann::json(nullptr);
}
nlohmann::json Bounds(const SettlingBounds& b) {
  return {
      {"observer_velocity", b.observer_velocity}, {"observer_position", b.observer_position}, {"tracking", b.tracking}};
}
nlohmann::json Gain(const TimeVaryingGain& g) {
  return {{"alpha_hat", g.alpha_hat},
          {"T", g.T},
          {"Tc", g.Tc},
          {"t0", g.t0},
          {"eta", g.Eta()},
          {"window_end", g.WindowEnd()},
          {"min", g.MinValue()},
          {"max", g.MaxValue()}};
}
}  // namespace

nlohmann::json BuildSummary(const Scenario& s, const Design& d, const RunMetrics& m, const RunStatus& st) {
  using nlohmann::json;
  const double h = s.Period();
  const auto tv = m.observer_velocity().Time(h);
  const auto tp = m.observer_position().Time(h);
  const auto tt = m.tracking().Time(h);
  json j;
  j["scenario"] = s.name;
  j["protocol"] = ProtocolName(s.protocol);
  j["mode"] = st.mode;
  j["scheme"] = SchemeName(s.simulation.scheme);
  j["dt"] = s.simulation.dt;
  j["period"] = h;
  j["duration"] = s.simulation.duration;
  j["n_followers"] = s.n();
  j["tolerance"] = {{"observer_velocity", m.observer_velocity().tolerance()},
                    {"observer_position", m.observer_position().tolerance()},
                    {"tracking", m.tracking().tolerance()}};
  j["settling_time"] = {
      {"observer_velocity", OptTime(tv)}, {"observer_position", OptTime(tp)}, {"tracking", OptTime(tt)}};
  j["bound"] = Bounds(d.bound);
  if (!d.not_guaranteed.empty()) {
    j["bound"]["kind"] = "target, not guaranteed (bounds_met_reason)";
  } else if (d.last_switch) {
    j["bound"]["kind"] = "corrected, counted from the last graph switch at t = " + std::to_string(*d.last_switch) +
                         " s (docs/switching.md)";
  } else {
    j["bound"]["kind"] = "corrected: what the construction delivers (docs/paper-notes.md items 5, 6)";
  }
  json switches = json::array();  // graph.schedule: when each graph took over
  for (std::size_t p = 1; p < d.phase_first_period.size(); ++p) {
    const long long k = d.phase_first_period[p];
    switches.push_back({{"period", k}, {"t", static_cast<double>(k) * s.Period()}, {"lambda_min", d.phase_lambda[p]}});
  }
  j["graph_switches"] = switches;
  // followers[i].offset: tracking is judged on x_i - d_i - x0 (docs/formations.md); null
  // without a formation.
  const std::vector<double> offsets = FormationOffsets(s);
  j["formation_offsets"] = offsets.empty() ? json(nullptr) : json(offsets);
  j["bound_paper"] = Bounds(d.bound_paper);
  auto slack = [](const std::optional<double>& t, double b) { return t ? json(b - *t) : json(nullptr); };
  j["slack"] = {{"observer_velocity", slack(tv, d.bound.observer_velocity)},
                {"observer_position", slack(tp, d.bound.observer_position)},
                {"tracking", slack(tt, d.bound.tracking)}};
  j["slack_paper"] = {{"observer_velocity", slack(tv, d.bound_paper.observer_velocity)},
                      {"observer_position", slack(tp, d.bound_paper.observer_position)},
                      {"tracking", slack(tt, d.bound_paper.tracking)}};
  // true: settled within the bound; false: settled after it, or still unsettled at a horizon that
  // reaches the bound; null: unsettled, but the horizon ended before the bound (undetermined).
  // A partial run is judged on what it recorded: a bound beyond its last recorded period is
  // undetermined, whether or not the error had settled by then (it may leave the tolerance again).
  const double horizon =
      st.completed ? s.simulation.duration : static_cast<double>(std::max(0LL, st.periods - 1)) * s.Period();
  const bool guaranteed = d.not_guaranteed.empty();
  const bool partial = !st.completed;
  auto met = [horizon, guaranteed, partial](const std::optional<double>& t, double b) {
    if (!guaranteed) return json(nullptr);  // no theorem gives a bound to meet (bounds_met_reason)
    if (partial && horizon < b) return json(nullptr);
    if (t) return json(*t <= b);
    return horizon < b ? json(nullptr) : json(false);
  };
  auto all = [](const json& v) {
    bool undetermined = false;
    for (const char* k : {"observer_velocity", "observer_position", "tracking"}) {
      if (v[k].is_null()) {
        undetermined = true;
      } else if (!v[k].get<bool>()) {
        return json(false);
      }
    }
    return undetermined ? json(nullptr) : json(true);
  };
  j["bounds_met"] = {{"observer_velocity", met(tv, d.bound.observer_velocity)},
                     {"observer_position", met(tp, d.bound.observer_position)},
                     {"tracking", met(tt, d.bound.tracking)}};
  j["bounds_met"]["all"] = all(j["bounds_met"]);
  j["bounds_met_paper"] = {{"observer_velocity", met(tv, d.bound_paper.observer_velocity)},
                           {"observer_position", met(tp, d.bound_paper.observer_position)},
                           {"tracking", met(tt, d.bound_paper.tracking)}};
  j["bounds_met_reason"] = guaranteed ? json(nullptr) : json(d.not_guaranteed);
  const SteadyState& ss = m.steady();
  // No period in the window (a partial run that stopped before it): no figure, null.
  auto measured = [&ss](double v) { return ss.samples > 0 ? json(v) : json(nullptr); };
  j["steady_state"] = {{"from", m.steady_from()},
                       {"position", measured(ss.position)},
                       {"velocity", measured(ss.velocity)},
                       {"position_estimate", measured(ss.position_estimate)},
                       {"velocity_estimate", measured(ss.velocity_estimate)},
                       {"periods", ss.samples}};
  json gains;
  gains["lambda_min"] = d.lambda_min;
  gains["lambda_from"] = d.directed ? "lambda_P (directed graph: a heuristic)" : "lambda_min(M)";
  gains["gamma_rho"] = d.gamma_rho;
  gains["gamma1"] = d.gamma1;
  gains["gamma2"] = d.gamma2;
  gains["u0max"] = d.u0max;
  gains["delta"] = d.delta;
  gains["kappa_x"] = d.observer.kappa_x;
  gains["kappa_v"] = d.observer.kappa_v;
  gains["zeta_x"] = d.observer.zeta_x;
  gains["zeta_v"] = d.observer.zeta_v;
  gains["kappa_x_min"] = d.kappa_x_min;
  gains["kappa_v_min"] = d.kappa_v_min;
  gains["from_theorem"] = d.gains_from_theorem;
  json zetas = json::array();
  for (const auto& c : d.controller) zetas.push_back(c.zeta);
  gains["zeta_i"] = zetas;
  if (!d.controller.empty()) {
    gains["c1"] = d.controller[0].c1;
    gains["G2"] = d.controller[0].g2;
  }
  if (d.schedule.time_varying) {
    gains["rho1"] = Gain(d.schedule.g1);
    gains["rho2"] = Gain(d.schedule.g2);
    gains["rho3"] = Gain(d.schedule.g3);
  }
  j["gains"] = gains;
  json conds = json::array();
  for (const auto& c : d.conditions) {
    conds.push_back({{"name", c.name}, {"theorem", c.theorem}, {"lhs", c.lhs}, {"rhs", c.rhs}, {"holds", c.holds}});
  }
  j["conditions"] = conds;
  j["conditions_hold"] = d.AllConditionsHold();
  j["partial"] = !st.completed;
  j["partial_reason"] = st.completed ? json(nullptr) : json(st.reason);
  j["periods_recorded"] = st.periods;
  j["periods_expected"] = s.Steps() + 1;
  j["wall_seconds"] = st.wall_seconds;
  return j;
}

std::string WriteTextFile(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return "cannot write " + path + ": " + std::strerror(errno);
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (written && closed) return "";
  const std::string why = std::strerror(written ? errno : write_errno);
  std::remove(path.c_str());  // no half-written file left looking like a result
  return "cannot write " + path + ": " + why;
}

void WriteJsonAtomic(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp";
  if (const std::string error = WriteTextFile(tmp, j.dump(2) + "\n"); !error.empty()) throw std::runtime_error(error);
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
}

void WritePlaceholderSummary(const std::string& path, const std::string& mode) {
  std::string text = PartialPlaceholder(mode).dump(2) + "\n";
  if (text.size() < kSummaryReserve) text.append(kSummaryReserve - text.size(), ' ');
  const std::string tmp = path + ".tmp";
  if (const std::string error = WriteTextFile(tmp, text); !error.empty()) throw std::runtime_error(error);
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
}

std::string OverwriteSummaryInPlace(const std::string& path, const nlohmann::json& j) {
  std::FILE* f = std::fopen(path.c_str(), "r+");
  if (f == nullptr) return "cannot open " + path + ": " + std::strerror(errno);
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  std::string text = j.dump() + "\n";
  if (size < 0 || static_cast<std::size_t>(size) < text.size()) {
    std::fclose(f);
    return path + " is too small to hold the summary in place";
  }
  text.append(static_cast<std::size_t>(size) - text.size(), ' ');
  std::rewind(f);
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  const int e = errno;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) return "writing " + path + " in place: " + std::strerror(e);
  return "";
}

nlohmann::json PartialPlaceholder(const std::string& mode) {
  return {{"mode", mode},
          {"partial", true},
          {"partial_reason", "the run did not finish: it is still running, or its process ended abnormally"}};
}

namespace {
std::string Num(const nlohmann::json& v, int prec = 4) {
  if (v.is_null()) return "not settled";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v.get<double>());
  return buf;
}

/// The settling time, "not settled", or "not by T s" when the horizon T ended before the bound.
std::string Settling(const nlohmann::json& j, const char* key) {
  if (!j["settling_time"][key].is_null() || !j["bounds_met"][key].is_null()) return Num(j["settling_time"][key]);
  char buf[64];
  std::snprintf(buf, sizeof buf, "not by %g s", j["duration"].get<double>());
  return buf;
}

/// "yes", "NO", or, when the horizon ended before a bound that was not reached, "undetermined:
/// s(e) not reached by t = 0.05 s; bound 2.41 s".
std::string BoundsVerdict(const nlohmann::json& j) {
  if (j.contains("bounds_met_reason") && j["bounds_met_reason"].is_string())
    return "not judged: " + j["bounds_met_reason"].get<std::string>();
  const auto& all = j["bounds_met"]["all"];
  if (!all.is_null()) return all.get<bool>() ? "yes" : "NO";
  std::string why;
  const char* keys[3] = {"observer_velocity", "observer_position", "tracking"};
  const char* names[3] = {"s(v~)", "s(x~)", "s(e)"};
  for (int r = 0; r < 3; ++r) {
    if (!j["bounds_met"][keys[r]].is_null()) continue;
    char part[160];
    std::snprintf(part, sizeof part, "%s not reached by t = %g s; bound %.2f s", names[r], j["duration"].get<double>(),
                  j["bound"][keys[r]].get<double>());
    why += (why.empty() ? "" : ", ") + std::string(part);
  }
  return "undetermined: " + why + " (the horizon ends before the bound: run longer)";
}

}  // namespace

std::string FormatSettlingTable(const nlohmann::json& j) {
  std::ostringstream o;
  const bool paper = j.value("scenario", "") == "paper-example";
  const bool autonomous = ParseEnum<Protocol>(j.value("protocol", "")) == Protocol::kAutonomous;
  o << "Protocol: " << j["protocol"].get<std::string>() << "   mode: " << j["mode"].get<std::string>()
    << "   scheme: " << j["scheme"].get<std::string>() << "   h = " << j["period"].get<double>() << " s\n";
  o << "                       settling T [s]   bound [s]   slack [s]   paper bound   paper slack";
  if (paper) o << "   paper Table 1 slack";
  o << "\n";
  const char* keys[3] = {"observer_velocity", "observer_position", "tracking"};
  const char* labels[3] = {"s(v~) observer vel.", "s(x~) observer pos.", "s(e)  tracking     "};
  const double table1_auto[3] = {0.08709, 0.8744, 0.743};
  const double table1_non[3] = {0.0023, 0.0016, 0.1154};
  for (int r = 0; r < 3; ++r) {
    char line[256];
    std::snprintf(line, sizeof line, "%s   %14s   %9s   %9s   %11s   %11s", labels[r], Settling(j, keys[r]).c_str(),
                  Num(j["bound"][keys[r]]).c_str(), Num(j["slack"][keys[r]]).c_str(),
                  Num(j["bound_paper"][keys[r]]).c_str(), Num(j["slack_paper"][keys[r]]).c_str());
    o << line;
    if (paper) {
      char p[32];
      std::snprintf(p, sizeof p, "   %19.4f", autonomous ? table1_auto[r] : table1_non[r]);
      o << p;
    }
    o << "   tol " << j["tolerance"][keys[r]].get<double>() << "\n";
  }
  if (j.contains("formation_offsets") && !j["formation_offsets"].is_null())
    o << "formation: s(e) is on the formation error x_i - d_i - x0 (followers[i].offset)\n";
  if (j.contains("dimension") && j["dimension"].get<int>() > 1)
    o << "agents in R^" << j["dimension"].get<int>() << ": every error is the largest over the axes (per axis in "
      << "summary.json's axes)\n";
  o << "bounds met (corrected): " << BoundsVerdict(j)
    << "   theorem conditions hold: " << (j["conditions_hold"].get<bool>() ? "yes" : "NO") << "\n";
  if (j["partial"].get<bool>()) o << "PARTIAL RUN: " << j["partial_reason"].get<std::string>() << "\n";
  return o.str();
}

std::string FormatDesign(const Scenario& s, const Design& d, const GraphModel& graph) {
  std::ostringstream o;
  o.precision(6);
  o << "Scenario " << s.name << ": N = " << d.n << " followers, protocol " << ProtocolName(s.protocol) << "\n";
  if (graph.directed) {
    o << "directed graph: min Re eig(M) = " << graph.min_real_eigenvalue
      << "   lambda_min((M + M')/2) = " << graph.lambda_symmetric_part << "\n";
    o << "lambda_P (used in place of lambda_min(M)) = " << d.lambda_min;
  } else {
    o << "lambda_min(M) = " << d.lambda_min;
  }
  o << "   gamma(rho) = " << d.gamma_rho << "   gamma1 = " << d.gamma1 << "   gamma2 = " << d.gamma2 << "\n";
  if (!d.phase_lambda.empty()) {
    o << "graph schedule: " << d.phase_lambda.size() << " graphs; lambda per graph:";
    for (std::size_t p = 0; p < d.phase_lambda.size(); ++p)
      o << " " << d.phase_lambda[p] << " (from period " << d.phase_first_period[p] << ")";
    o << "\n  the gains use the smallest; the bounds count from the last switch, t = " << d.last_switch.value_or(0.0)
      << " s (docs/switching.md)\n";
  }
  o << "u0max = " << d.u0max << "\n\nObserver gains ("
    << (d.gains_from_theorem ? "from the theorem" : "given explicitly") << "):\n";
  o << "  kappa_x = " << d.observer.kappa_x << "   (theorem: >= " << d.kappa_x_min << ")\n";
  o << "  kappa_v = " << d.observer.kappa_v << "   (theorem: >= " << d.kappa_v_min << ")\n";
  o << "  zeta_x  = " << d.observer.zeta_x << "\n  zeta_v  = " << d.observer.zeta_v
    << "   (kappa_v zeta_v = " << d.observer.kappa_v * d.observer.zeta_v << ")\n";
  o << "Controller gains: c1 = gamma1^2/That_c1^2 = " << d.controller[0].c1
    << "   G2 = gamma2/That_c2 = " << d.controller[0].g2 << "\n  zeta_i =";
  for (const auto& c : d.controller) o << " " << c.zeta;
  o << "\n";
  if (d.schedule.time_varying) {
    const TimeVaryingGain* g[3] = {&d.schedule.g1, &d.schedule.g2, &d.schedule.g3};
    for (int i = 0; i < 3; ++i) {
      o << "  rho" << i + 1 << ": alpha_hat = " << g[i]->alpha_hat << ", T = " << g[i]->T << ", Tc = " << g[i]->Tc
        << ", window [" << g[i]->t0 << ", " << g[i]->WindowEnd() << "), eta = " << g[i]->Eta() << ", range ["
        << g[i]->MinValue() << ", " << g[i]->MaxValue() << "]\n";
    }
  }
  o << "\nTheorem conditions:\n";
  for (const auto& c : d.conditions) {
    char line[256];
    std::snprintf(line, sizeof line, "  [%s] %-48s %12.6g vs %-12.6g (%s)\n", c.holds ? " ok " : "FAIL", c.name.c_str(),
                  c.lhs, c.rhs, c.theorem.c_str());
    o << line;
  }
  o << "\nSettling-time bounds [s]      paper's statement   what the math delivers\n";
  char line[256];
  std::snprintf(line, sizeof line, "  observer velocity            %10.4f          %10.4f\n",
                d.bound_paper.observer_velocity, d.bound.observer_velocity);
  o << line;
  std::snprintf(line, sizeof line, "  observer position (T_o)      %10.4f          %10.4f\n",
                d.bound_paper.observer_position, d.bound.observer_position);
  o << line;
  std::snprintf(line, sizeof line, "  tracking                     %10.4f          %10.4f\n", d.bound_paper.tracking,
                d.bound.tracking);
  o << line;
  if (!d.not_guaranteed.empty()) {
    o << "\nNOT GUARANTEED: " << d.not_guaranteed << ". The bounds above are targets; measure them with "
      << "`ftc verify`.\n";
  } else if (!d.AllConditionsHold()) {
    o << "\nWARNING: some theorem conditions do not hold; the bounds are not guaranteed.\n";
  }
  if (d.schedule.time_varying) {
    const TimeVaryingGain* g[2] = {&d.schedule.g1, &d.schedule.g2};
    const char* name[2] = {"T_alpha", "T_beta"};
    for (int i = 0; i < 2; ++i) {
      if (g[i]->TauCovered() >= g[i]->Tc * (1.0 - 1e-9)) continue;
      char why[600];
      std::snprintf(why, sizeof why,
                    "%s%s = %g s (non_autonomous.design: %s): its window covers %.4g s of tau-time, less than the "
                    "deadline %g s, so Theorem 5's bound for the %s estimate is not guaranteed; "
                    "non_autonomous.design: corrected takes %s >= %.6g s (docs/paper-notes.md, \"Theorem 5, "
                    "corrected\").\n",
                    i == 0 ? "\nTheorem 5's window condition fails: " : "Theorem 5's window condition fails: ", name[i],
                    g[i]->T,
                    s.non_autonomous.design == NonAutonomousDesign::kPaper ? "paper, the paper's value" : "corrected",
                    g[i]->TauCovered(), g[i]->Tc, i == 0 ? "velocity" : "position", name[i],
                    SmallestCoveringHorizon(g[i]->alpha_hat, g[i]->Tc));
      o << why;
    }
  }
  return o.str();
}

}  // namespace ftc
