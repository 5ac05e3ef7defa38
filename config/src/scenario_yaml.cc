#include "ftc/scenario_yaml.h"

#include "ftc/modes.h"
#include "ftc/time_varying_gain.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "paper_example_yaml.h"
#include "yaml_checks.h"

namespace ftc {

namespace {

std::string Join(const std::vector<std::string>& errors) {
  std::string s;
  for (const auto& e : errors) s += (s.empty() ? "" : "\n") + e;
  return s;
}

/// Walks the YAML tree, collecting errors with key paths and lines.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  std::vector<std::string> errors;
  std::map<std::string, int> lines;  ///< key path -> line (1-based), for validation messages
  /// The follower list or the graph could not be read as a whole: the validator's graph checks
  /// would speak of the defaults, not of what the file wrote.
  bool graph_unread = false;
  /// graph.leader_links could not be read: every b_i stayed 0.
  bool links_unread = false;

  void Error(const std::string& path, const YAML::Node& n, const std::string& what) {
    std::ostringstream o;
    o << source_ << ": " << path << ": " << what;
    if (n.IsDefined() && n.Mark().line >= 0) o << " (line " << n.Mark().line + 1 << ")";
    errors.push_back(o.str());
  }

  /// Checks that `n` is a map with only `allowed` keys; records lines of each key.
  bool Map(const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed) {
    if (!n.IsMap()) {
      Error(path, n, "expected a mapping");
      return false;
    }
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      const std::string sub = path.empty() ? key : path + "." + key;
      lines[sub] = kv.first.Mark().line + 1;
      if (allowed.count(key) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Error(sub, kv.first, "unknown key (allowed here: " + list + ")");
      }
    }
    return true;
  }

  static std::string Sub(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  bool Number(const YAML::Node& n, const std::string& path, double* out) {
    if (!n.IsScalar()) {
      Error(path, n, "expected a number");
      return false;
    }
    double v = 0.0;
    if (!YAML::convert<double>::decode(n, v)) {
      Error(path, n, "expected a number, got '" + n.Scalar() + "'");
      return false;
    }
    if (!std::isfinite(v)) {
      Error(path, n, "must be a finite number, got '" + n.Scalar() + "'");
      return false;
    }
    *out = v;
    return true;
  }

  /// Records the line of a list item or a key that Map() does not visit.
  void Line(const std::string& path, const YAML::Node& n) {
    if (n.IsDefined() && n.Mark().line >= 0) lines[path] = n.Mark().line + 1;
  }

  void ReqNumber(const YAML::Node& m, const std::string& path, const std::string& key, double* out) {
    const YAML::Node n = m[key];
    if (!n.IsDefined() || n.IsNull())
      Error(Sub(path, key), m, "missing (required)");
    else
      Number(n, Sub(path, key), out);
  }

  void OptNumber(const YAML::Node& m, const std::string& path, const std::string& key, double* out) {
    const YAML::Node n = m[key];
    if (n.IsDefined() && !n.IsNull()) Number(n, Sub(path, key), out);
  }
  void OptNumber(const YAML::Node& m, const std::string& path, const std::string& key, std::optional<double>* out) {
    const YAML::Node n = m[key];
    if (n.IsDefined() && !n.IsNull()) {
      double v = 0.0;
      if (Number(n, Sub(path, key), &v)) *out = v;
    }
  }
  bool String(const YAML::Node& n, const std::string& path, std::string* out) {
    if (!n.IsScalar()) {
      Error(path, n, "expected a string");
      return false;
    }
    *out = n.Scalar();
    return true;
  }
  bool Int(const YAML::Node& n, const std::string& path, int* out) {
    double v = 0.0;
    if (!Number(n, path, &v)) return false;
    if (v != std::floor(v) || std::fabs(v) > 1e9) {
      Error(path, n, "expected a whole number");
      return false;
    }
    *out = static_cast<int>(v);
    return true;
  }

  std::string source_;
};

/// graph.edges (or graph.schedule[p].edges) at `path`: a list of [i, j] or [i, j, weight].
void ReadEdges(Reader& r, const YAML::Node& e, const std::string& path, std::vector<Edge>* edges) {
  if (!e.IsDefined() || e.IsNull()) return;
  if (!e.IsSequence()) {
    r.Error(path, e, "expected a list of [i, j] or [i, j, weight]");
    return;
  }
  for (std::size_t m = 0; m < e.size(); ++m) {
    const std::string ep = path + "[" + std::to_string(m + 1) + "]";
    r.Line(ep, e[m]);
    if (!e[m].IsSequence() || (e[m].size() != 2 && e[m].size() != 3)) {
      r.Error(ep, e[m], "expected [i, j] or [i, j, weight]");
      continue;
    }
    Edge ed;
    r.Int(e[m][0], ep + "[1]", &ed.i);
    r.Int(e[m][1], ep + "[2]", &ed.j);
    if (e[m].size() == 3) r.Number(e[m][2], ep + "[3]", &ed.weight);
    edges->push_back(ed);
  }
}

/// graph.leader_links (or a schedule entry's) at `path`: {i: b_i}. False when it is no mapping.
bool ReadLeaderLinks(Reader& r, const YAML::Node& b, const YAML::Node& parent, const std::string& path, int n,
                     std::vector<double>* links) {
  links->assign(static_cast<std::size_t>(n), 0.0);
  if (!b.IsDefined() || !b.IsMap()) {
    r.Error(path, b.IsDefined() ? b : parent, "expected a mapping follower -> b_i, e.g. {1: 1.0}");
    return false;
  }
  for (const auto& kv : b) {
    int i = 0;
    const std::string bp = path + "." + kv.first.Scalar();
    r.Line(bp, kv.first);
    if (!r.Int(kv.first, bp, &i)) continue;
    if (i < 1 || i > n) {
      r.Error(bp, kv.first, "follower index out of range 1.." + std::to_string(n));
      continue;
    }
    r.Number(kv.second, bp, &(*links)[static_cast<std::size_t>(i - 1)]);
  }
  return true;
}

/// graph.schedule: a list of {from: t, edges: [...], leader_links: {...}} (graph.h, GraphPhase).
void ReadSchedule(Reader& r, const YAML::Node& sch, Graph* g) {
  if (!sch.IsSequence()) {
    r.Error("graph.schedule", sch, "expected a list of {from: t, edges: [...], leader_links: {...}}");
    return;
  }
  for (std::size_t p = 0; p < sch.size(); ++p) {
    const std::string at = "graph.schedule[" + std::to_string(p + 1) + "]";
    r.Line(at, sch[p]);
    if (!r.Map(sch[p], at, {"from", "edges", "leader_links"})) continue;
    GraphPhase phase;
    r.ReqNumber(sch[p], at, "from", &phase.from);
    ReadEdges(r, sch[p]["edges"], at + ".edges", &phase.edges);
    ReadLeaderLinks(r, sch[p]["leader_links"], sch[p], at + ".leader_links", g->n, &phase.leader_links);
    g->schedule.push_back(std::move(phase));
  }
}

void ReadSignal(Reader& r, const YAML::Node& n, const std::string& path, Signal* s) {
  if (!n.IsDefined() || n.IsNull()) return;
  if (n.IsScalar()) {  // a bare number is a constant signal
    double v = 0.0;
    if (r.Number(n, path, &v)) *s = Signal::Constant(v);
    return;
  }
  if (!r.Map(n, path, {"type", "value", "amplitude", "omega", "phase", "offset", "quadrature", "segments"})) return;
  std::string type;
  if (!n["type"].IsDefined()) {
    r.Error(path + ".type", n, "missing (one of: constant, sine, cosine, piecewise)");
    return;
  }
  if (!r.String(n["type"], path + ".type", &type)) return;
  Signal out;
  // The parameters that define the signal have no default: a forgotten one is an error, never 0.
  auto required = [&](const char* key, double* v, const std::string& why) {
    if (!n[key].IsDefined()) {
      r.Error(path + "." + key, n, "missing: " + why);
    } else {
      r.Number(n[key], path + "." + key, v);
    }
  };
  if (type == "constant") {
    out.kind = Signal::Kind::kConstant;
    required("value", &out.value, "a constant signal needs its value");
  } else if (type == "sine" || type == "cosine") {
    out.kind = type == "sine" ? Signal::Kind::kSine : Signal::Kind::kCosine;
    required("amplitude", &out.amplitude, "a " + type + " needs its amplitude (phase and offset default to 0)");
    required("omega", &out.omega, "a " + type + " needs its angular frequency omega [rad/s]");
    r.OptNumber(n, path, "phase", &out.phase);
    r.OptNumber(n, path, "offset", &out.offset);
    r.OptNumber(n, path, "quadrature", &out.quadrature);
  } else if (type == "piecewise") {
    out.kind = Signal::Kind::kPiecewise;
    const YAML::Node seg = n["segments"];
    if (!seg.IsSequence() || seg.size() == 0) {
      r.Error(path + ".segments", seg.IsDefined() ? seg : n, "expected a list of {value, until} (last without until)");
    } else {
      for (std::size_t m = 0; m < seg.size(); ++m) {
        const std::string sp = path + ".segments[" + std::to_string(m + 1) + "]";
        if (!r.Map(seg[m], sp, {"value", "until"})) continue;
        double v = 0.0;
        if (!seg[m]["value"].IsDefined())
          r.Error(sp + ".value", seg[m], "missing");
        else
          r.Number(seg[m]["value"], sp + ".value", &v);
        out.values.push_back(v);
        if (m + 1 < seg.size()) {
          double until = 0.0;
          if (!seg[m]["until"].IsDefined())
            r.Error(sp + ".until", seg[m], "missing (every segment but the last needs one)");
          else
            r.Number(seg[m]["until"], sp + ".until", &until);
          out.breaks.push_back(until);
        } else if (seg[m]["until"].IsDefined()) {
          r.Error(sp + ".until", seg[m]["until"], "the last segment holds forever and takes no 'until'");
        }
      }
    }
  } else {
    r.Error(path + ".type", n["type"],
            "unknown signal type '" + type + "' (one of: constant, sine, cosine, piecewise)");
  }
  *s = out;
}

void ReadPqk(Reader& r, const YAML::Node& n, const std::string& path, PqkParams* p, const std::string& prefix) {
  r.OptNumber(n, path, prefix + "alpha", &p->alpha);
  r.OptNumber(n, path, prefix + "beta", &p->beta);
  r.OptNumber(n, path, "p", &p->p);
  r.OptNumber(n, path, "q", &p->q);
  r.OptNumber(n, path, "k", &p->k);
}

void ReadTriple(Reader& r, const YAML::Node& n, const std::string& path, double out[3]) {
  if (!n.IsDefined() || n.IsNull()) return;
  if (!n.IsSequence() || n.size() != 3) {
    r.Error(path, n, "expected a list of three numbers");
    return;
  }
  for (std::size_t i = 0; i < 3; ++i) r.Number(n[i], path + "[" + std::to_string(i + 1) + "]", &out[i]);
}

/// non_autonomous: with `design: corrected` (the default) T_alpha and T_beta must let each
/// window cover its deadline in tau-time (TimeVaryingGain::TauCovered() >= T_c; the paper's
/// 0.016 and 0.055 s do not), and default to the smallest that do; `design: paper` takes T as
/// given, for reproducing the paper. Reads after `observer` (the deadlines).
void ReadNonAutonomous(Reader& r, const YAML::Node& na, Scenario& s) {
  NonAutonomousSpec& spec = s.non_autonomous;
  spec.design = NonAutonomousDesign::kCorrected;
  bool given = false;
  if (na.IsDefined() && r.Map(na, "non_autonomous", {"design", "alpha_hat", "T", "Tc3", "t0"})) {
    if (const YAML::Node d = na["design"]; d.IsDefined()) {
      std::string text;
      if (r.String(d, "non_autonomous.design", &text)) {
        if (text == "paper") {
          spec.design = NonAutonomousDesign::kPaper;
        } else if (text != "corrected") {
          r.Error("non_autonomous.design", d, "must be corrected or paper, got '" + text + "'");
        }
      }
    }
    ReadTriple(r, na["alpha_hat"], "non_autonomous.alpha_hat", spec.alpha_hat);
    given = na["T"].IsDefined();
    ReadTriple(r, na["T"], "non_autonomous.T", spec.horizon);
    r.OptNumber(na, "non_autonomous", "Tc3", &spec.tc3);
    r.OptNumber(na, "non_autonomous", "t0", &spec.t0);
  }
  if (spec.design == NonAutonomousDesign::kPaper) return;
  const double deadline[2] = {s.observer.deadline_velocity, s.observer.deadline_position};
  const char* name[2] = {"T_alpha", "T_beta"};
  for (int i = 0; i < 2; ++i) {
    if (!(spec.alpha_hat[i] > 0.0) || !(deadline[i] > 0.0)) continue;  // reported by the validator
    const double smallest = SmallestCoveringHorizon(spec.alpha_hat[i], deadline[i]);
    if (!given) {
      spec.horizon[i] = smallest;
    } else if (spec.horizon[i] < smallest * (1.0 - 1e-12)) {
      char why[300];
      std::snprintf(why, sizeof why,
                    "%s = %g s is too short for design: corrected: its window covers %.6g s of tau-time, less than "
                    "the deadline %g s; give at least %.6g s, or design: paper to reproduce the paper",
                    name[i], spec.horizon[i],
                    TimeVaryingGain{spec.alpha_hat[i], spec.horizon[i], deadline[i], 0.0}.TauCovered(), deadline[i],
                    smallest);
      r.Error("non_autonomous.T", na["T"], why);
    }
  }
}

/// One axis's entry of a per-axis key (dimension: d, docs/dimensions.md): where d = 1 the value
/// itself; where d > 1 entry a+1 of a list of d values, or, for a bound (`for_all`), one value
/// that serves every axis. A wrong shape is reported once, at axis 0. `*where` gets the path of
/// the entry ("followers[2].x[3]"). Undefined when the key is absent or of the wrong shape.
YAML::Node AxisValue(Reader& r, const YAML::Node& m, const std::string& path, const std::string& key, int d, int a,
                     bool for_all, std::string* where) {
  const YAML::Node n = m[key];
  *where = Reader::Sub(path, key);
  if (!n.IsDefined() || n.IsNull() || d == 1) return n;
  if (n.IsSequence()) {
    if (n.size() == static_cast<std::size_t>(d)) {
      *where += "[" + std::to_string(a + 1) + "]";
      return n[static_cast<std::size_t>(a)];
    }
    if (a == 0)
      r.Error(*where, n,
              "expected a list of " + std::to_string(d) + " values, one per axis (dimension: " + std::to_string(d) +
                  "), got " + std::to_string(n.size()));
    return YAML::Node(YAML::NodeType::Undefined);
  }
  if (for_all && n.IsScalar()) return n;
  if (a == 0)
    r.Error(*where, n,
            "expected a list of " + std::to_string(d) + " values, one per axis (dimension: " + std::to_string(d) + ")");
  return YAML::Node(YAML::NodeType::Undefined);
}

void AxisNumber(Reader& r, const YAML::Node& m, const std::string& path, const std::string& key, int d, int a,
                bool required, double* out) {
  if (!m[key].IsDefined() || m[key].IsNull()) {
    if (required && a == 0) r.Error(Reader::Sub(path, key), m, "missing (required)");
    return;
  }
  std::string where;
  const YAML::Node n = AxisValue(r, m, path, key, d, a, false, &where);
  if (n.IsDefined()) r.Number(n, where, out);
}

void AxisBound(Reader& r, const YAML::Node& m, const std::string& path, const std::string& key, int d, int a,
               std::optional<double>* out) {
  std::string where;
  const YAML::Node n = AxisValue(r, m, path, key, d, a, true, &where);
  if (!n.IsDefined() || n.IsNull()) return;
  double v = 0.0;
  if (r.Number(n, where, &v)) *out = v;
}

void AxisSignal(Reader& r, const YAML::Node& m, const std::string& path, const std::string& key, int d, int a,
                Signal* out) {
  std::string where;
  const YAML::Node n = AxisValue(r, m, path, key, d, a, false, &where);
  ReadSignal(r, n, where, out);
}

/// The leader block, axis a of d.
void ReadLeaderAxis(Reader& r, const YAML::Node& l, int d, int a, LeaderSpec* out) {
  AxisNumber(r, l, "leader", "x", d, a, d > 1, &out->x0);  // no default position in the plane
  AxisNumber(r, l, "leader", "v", d, a, d > 1, &out->v0);
  if (d > 1 && !l["input"].IsDefined()) {
    if (a == 0) r.Error("leader.input", l, "missing (required where dimension > 1: one signal per axis)");
  } else {
    AxisSignal(r, l, "leader", "input", d, a, &out->input);
  }
  AxisBound(r, l, "leader", "u_max", d, a, &out->u_max);
}

/// Follower fp's entry, axis a of d. The initial state and estimate have no default: a
/// follower that leaves one out would silently start at 0.
void ReadFollowerAxis(Reader& r, const YAML::Node& f, const std::string& fp, int d, int a, FollowerSpec* out) {
  AxisNumber(r, f, fp, "x", d, a, true, &out->x0);
  AxisNumber(r, f, fp, "v", d, a, true, &out->v0);
  AxisNumber(r, f, fp, "xhat", d, a, true, &out->xhat0);
  AxisNumber(r, f, fp, "vhat", d, a, true, &out->vhat0);
  AxisSignal(r, f, fp, "disturbance", d, a, &out->disturbance);
  AxisBound(r, f, fp, "delta", d, a, &out->delta);
  AxisNumber(r, f, fp, "offset", d, a, false, &out->offset);  // default 0: no formation
}

/// `dimension`: 1 (the paper's scalar agents, the default) to kMaxDimension.
int ReadDimension(Reader& r, const YAML::Node& root) {
  const YAML::Node n = root["dimension"];
  if (!n.IsDefined() || n.IsNull()) return 1;
  int d = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, d) || d < 1 || d > kMaxDimension) {
    r.Error("dimension", n,
            "expected 1, 2 or 3 (agents on a line, in the plane, in space), got '" +
                (n.IsScalar() ? n.Scalar() : std::string("a collection")) + "'");
    return 1;
  }
  return d;
}

Scenario ParseRoot(Reader& r, const YAML::Node& root) {
  Scenario s = PaperExample();  // defaults for every parameter block
  if (!r.Map(root, "",
             {"name", "protocol", "dimension", "leader", "followers", "graph", "observer", "controller",
              "non_autonomous", "simulation"}))
    return s;
  if (root["name"].IsDefined()) r.String(root["name"], "name", &s.name);
  if (root["protocol"].IsDefined()) {
    std::string p;
    if (r.String(root["protocol"], "protocol", &p)) {
      if (const auto v = ParseEnum<Protocol>(p))
        s.protocol = *v;
      else
        r.Error("protocol", root["protocol"], "unknown protocol '" + p + "' (" + EnumChoices<Protocol>(" or ") + ")");
    }
  }
  const int dim = ReadDimension(r, root);
  s.extra_axes.assign(static_cast<std::size_t>(dim - 1), AxisSpec{});
  const YAML::Node l = root["leader"];
  if (dim > 1 && !l.IsDefined()) r.Error("leader", root, "missing (required where dimension > 1)");
  if (l.IsDefined() && r.Map(l, "leader", {"x", "v", "input", "u_max"})) {
    for (int a = 0; a < dim; ++a)
      ReadLeaderAxis(r, l, dim, a, a == 0 ? &s.leader : &s.extra_axes[static_cast<std::size_t>(a - 1)].leader);
  }
  // Graph and followers have no defaults once given: a file that sets one must set both.
  const YAML::Node g = root["graph"];
  const YAML::Node fs = root["followers"];
  if (g.IsDefined() != fs.IsDefined()) {
    r.Error(g.IsDefined() ? "followers" : "graph", root, "a scenario that gives 'graph' or 'followers' must give both");
    r.graph_unread = true;
  }
  if (fs.IsDefined() && fs.IsSequence() && fs.size() > static_cast<std::size_t>(kMaxFollowers)) {
    // Checked before anything per follower is built (the graph's matrices are N x N).
    r.Error("followers", fs,
            std::to_string(fs.size()) + " followers: at most " + std::to_string(kMaxFollowers) + " are supported");
    r.graph_unread = true;
    return s;
  }
  if (dim > 1 && !fs.IsDefined()) r.Error("followers", root, "missing (required where dimension > 1)");
  if (fs.IsDefined()) {
    s.followers.clear();
    if (!fs.IsSequence() || fs.size() == 0) {
      r.Error("followers", fs, "expected a non-empty list of followers");
      r.graph_unread = true;
    } else {
      for (std::size_t i = 0; i < fs.size(); ++i) {
        const std::string fp = "followers[" + std::to_string(i + 1) + "]";
        r.Line(fp, fs[i]);
        std::vector<FollowerSpec> f(static_cast<std::size_t>(dim));
        if (r.Map(fs[i], fp, {"x", "v", "xhat", "vhat", "disturbance", "delta", "offset"})) {
          for (int a = 0; a < dim; ++a) ReadFollowerAxis(r, fs[i], fp, dim, a, &f[static_cast<std::size_t>(a)]);
        }
        s.followers.push_back(f[0]);
        for (int a = 1; a < dim; ++a)
          s.extra_axes[static_cast<std::size_t>(a - 1)].followers.push_back(f[static_cast<std::size_t>(a)]);
      }
    }
  }
  if (g.IsDefined()) {
    s.graph = Graph{};
    s.graph.n = static_cast<int>(s.followers.size());
    s.graph.leader_links.assign(s.followers.size(), 0.0);
    if (!r.Map(g, "graph", {"edges", "leader_links", "directed", "schedule"})) {
      r.graph_unread = true;
    } else {
      if (const YAML::Node d = g["directed"]; d.IsDefined() && !d.IsNull()) {
        if (!d.IsScalar() || !YAML::convert<bool>::decode(d, s.graph.directed))
          r.Error("graph.directed", d,
                  "expected true or false, got '" + (d.IsScalar() ? d.Scalar() : "a collection") + "'");
      }
      ReadEdges(r, g["edges"], "graph.edges", &s.graph.edges);
      if (!ReadLeaderLinks(r, g["leader_links"], g, "graph.leader_links", s.graph.n, &s.graph.leader_links))
        r.links_unread = true;
      if (const YAML::Node sch = g["schedule"]; sch.IsDefined() && !sch.IsNull()) ReadSchedule(r, sch, &s.graph);
    }
  }
  if (const YAML::Node o = root["observer"]; o.IsDefined()) {
    if (r.Map(o, "observer",
              {"alpha", "beta", "p", "q", "k", "deadline_velocity", "deadline_position", "zeta_x", "kappa_x", "kappa_v",
               "zeta_v"})) {
      ReadPqk(r, o, "observer", &s.observer.rho, "");
      r.OptNumber(o, "observer", "deadline_velocity", &s.observer.deadline_velocity);
      r.OptNumber(o, "observer", "deadline_position", &s.observer.deadline_position);
      r.OptNumber(o, "observer", "zeta_x", &s.observer.zeta_x);
      r.OptNumber(o, "observer", "kappa_x", &s.observer.kappa_x);
      r.OptNumber(o, "observer", "kappa_v", &s.observer.kappa_v);
      r.OptNumber(o, "observer", "zeta_v", &s.observer.zeta_v);
    }
  }
  if (const YAML::Node c = root["controller"]; c.IsDefined()) {
    if (r.Map(c, "controller", {"alpha1", "beta1", "alpha2", "beta2", "p", "q", "k", "T1", "T2", "zeta", "start"})) {
      r.OptNumber(c, "controller", "alpha1", &s.controller.alpha1);
      r.OptNumber(c, "controller", "beta1", &s.controller.beta1);
      ReadPqk(r, c, "controller", &s.controller.rho2, "");
      r.OptNumber(c, "controller", "alpha2", &s.controller.rho2.alpha);
      r.OptNumber(c, "controller", "beta2", &s.controller.rho2.beta);
      r.OptNumber(c, "controller", "T1", &s.controller.that_c1);
      r.OptNumber(c, "controller", "T2", &s.controller.that_c2);
      r.OptNumber(c, "controller", "zeta", &s.controller.zeta);
      r.OptNumber(c, "controller", "start", &s.controller.start);
    }
  }
  ReadNonAutonomous(r, root["non_autonomous"], s);
  if (const YAML::Node sim = root["simulation"]; sim.IsDefined()) {
    if (r.Map(sim, "simulation",
              {"dt", "period", "duration", "tolerance", "tolerances", "sample_period", "steady_from", "scheme"})) {
      SimulationSpec& ss = s.simulation;
      r.OptNumber(sim, "simulation", "dt", &ss.dt);
      r.OptNumber(sim, "simulation", "period", &ss.period);
      r.OptNumber(sim, "simulation", "duration", &ss.duration);
      r.OptNumber(sim, "simulation", "tolerance", &ss.tolerance);
      r.OptNumber(sim, "simulation", "sample_period", &ss.sample_period);
      r.OptNumber(sim, "simulation", "steady_from", &ss.steady_from);
      if (const YAML::Node t = sim["tolerances"]; t.IsDefined()) {
        if (r.Map(t, "simulation.tolerances", {"observer_velocity", "observer_position", "tracking"})) {
          r.OptNumber(t, "simulation.tolerances", "observer_velocity", &ss.tolerance_observer_velocity);
          r.OptNumber(t, "simulation.tolerances", "observer_position", &ss.tolerance_observer_position);
          r.OptNumber(t, "simulation.tolerances", "tracking", &ss.tolerance_tracking);
        }
      }
      if (sim["scheme"].IsDefined()) {
        std::string sch;
        if (r.String(sim["scheme"], "simulation.scheme", &sch)) {
          if (const auto v = ParseEnum<Scheme>(sch))
            ss.scheme = *v;
          else
            r.Error("simulation.scheme", sim["scheme"],
                    "unknown scheme '" + sch + "' (" + EnumChoices<Scheme>(" or ") + ")");
        }
      }
    }
  }
  return s;
}

}  // namespace

ScenarioError::ScenarioError(std::vector<std::string> errors, std::string label)
    : std::runtime_error(Join(errors)), errors_(std::move(errors)), label_(std::move(label)) {}

Scenario ParseScenario(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError({source + ": not valid YAML: " + e.what()});
  }
  if (!root.IsDefined() || root.IsNull())
    throw ScenarioError({source + ": the scenario is empty (no keys); give no scenario to run the paper's example"});
  Reader r(source);
  yaml::FindDuplicateKeys(root, "", source, &r.errors);
  Scenario s = ParseRoot(r, root);
  // One pass: the reader's errors and the validator's together. A field the reader could not
  // take keeps its default (a bad edge is left out), so the validator does not repeat it; only
  // an unreadable follower list or graph, or unreadable leader links, would make its checks
  // speak of values nobody wrote, and those checks are left out.
  std::vector<std::string> errors = r.errors;
  for (const auto& e : ValidateScenario(s)) {
    if (r.graph_unread && (e.rfind("graph", 0) == 0 || e.rfind("followers: ", 0) == 0)) continue;
    if (r.links_unread && e.rfind("graph.leader_links: no follower hears", 0) == 0) continue;
    // Name the line where the validated field was written, when the file wrote it.
    const auto colon = e.find(':');
    std::string field = colon == std::string::npos ? "" : e.substr(0, colon);
    std::string where;
    for (std::string f = field; !f.empty();) {
      if (auto it = r.lines.find(f); it != r.lines.end()) {
        where = " (line " + std::to_string(it->second) + ")";
        break;
      }
      const auto cut = f.find_last_of(".[");
      if (cut == std::string::npos) break;
      f = f.substr(0, cut);
    }
    errors.push_back(source + ": " + e + where);
  }
  if (!errors.empty()) throw ScenarioError(errors);
  return s;
}

Scenario LoadScenarioFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw ScenarioError({path + ": cannot open the scenario file (no such file)"});
  if (fs::is_directory(st)) throw ScenarioError({path + ": is a directory, not a scenario file"});
  if (!fs::is_regular_file(st)) throw ScenarioError({path + ": is not a regular file (a scenario is a YAML file)"});
  if (fs::file_size(path, ec) > kMaxScenarioBytes)
    throw ScenarioError({path + ": the file is larger than " + std::to_string(kMaxScenarioBytes >> 20) +
                         " MiB; a scenario of " + std::to_string(kMaxFollowers) + " followers needs far less"});
  std::ifstream in(path);
  if (!in) throw ScenarioError({path + ": cannot open the scenario file (" + std::strerror(errno) + ")"});
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), path);
}

const std::string& DefaultScenarioText() {
  static const std::string kText(kPaperExampleYaml);
  return kText;
}

Scenario DefaultScenario() {
  return ParseScenario(DefaultScenarioText(), "embedded paper-example.yaml");
}

namespace {
void EmitSignal(YAML::Emitter& e, const Signal& s) {
  e << YAML::BeginMap << YAML::Key << "type" << YAML::Value << KindName(s.kind);
  switch (s.kind) {
    case Signal::Kind::kConstant:
      e << YAML::Key << "value" << YAML::Value << s.value;
      break;
    case Signal::Kind::kSine:
    case Signal::Kind::kCosine:
      e << YAML::Key << "amplitude" << YAML::Value << s.amplitude << YAML::Key << "omega" << YAML::Value << s.omega
        << YAML::Key << "phase" << YAML::Value << s.phase << YAML::Key << "offset" << YAML::Value << s.offset;
      if (s.quadrature != 0.0) e << YAML::Key << "quadrature" << YAML::Value << s.quadrature;
      break;
    case Signal::Kind::kPiecewise:
      e << YAML::Key << "segments" << YAML::Value << YAML::BeginSeq;
      for (std::size_t m = 0; m < s.values.size(); ++m) {
        e << YAML::Flow << YAML::BeginMap << YAML::Key << "value" << YAML::Value << s.values[m];
        if (m < s.breaks.size()) e << YAML::Key << "until" << YAML::Value << s.breaks[m];
        e << YAML::EndMap;
      }
      e << YAML::EndSeq;
      break;
  }
  e << YAML::EndMap;
}
template <typename T>
void KV(YAML::Emitter& e, const char* k, const T& v) {
  e << YAML::Key << k << YAML::Value << v;
}
void KVOpt(YAML::Emitter& e, const char* k, const std::optional<double>& v) {
  if (v) e << YAML::Key << k << YAML::Value << *v;
}
}  // namespace

std::string ScenarioToYaml(const Scenario& s) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  KV(e, "name", s.name);
  KV(e, "protocol", ProtocolName(s.protocol));
  const int dim = s.dimension();
  if (dim > 1) KV(e, "dimension", dim);
  std::vector<Scenario> axes;
  axes.reserve(static_cast<std::size_t>(dim));
  for (int a = 0; a < dim; ++a) axes.push_back(AxisScenario(s, a));
  // A per-axis key: the value where d = 1, a flow list of d values where d > 1.
  const auto per_axis = [&](const char* k, const auto& get) {
    e << YAML::Key << k << YAML::Value;
    if (dim == 1) {
      e << get(axes[0]);
      return;
    }
    e << YAML::Flow << YAML::BeginSeq;
    for (const Scenario& x : axes) e << get(x);
    e << YAML::EndSeq;
  };
  const auto per_axis_signal = [&](const char* k, const auto& get) {
    e << YAML::Key << k << YAML::Value;
    if (dim > 1) e << YAML::BeginSeq;
    for (const Scenario& x : axes) EmitSignal(e, get(x));
    if (dim > 1) e << YAML::EndSeq;
  };
  // Optional bounds: written where given on every axis (the parser takes one value for all).
  const auto per_axis_opt = [&](const char* k, const auto& get) {
    for (const Scenario& x : axes)
      if (!get(x)) return;
    per_axis(k, [&](const Scenario& x) { return *get(x); });
  };
  e << YAML::Key << "leader" << YAML::Value << YAML::BeginMap;
  per_axis("x", [](const Scenario& x) { return x.leader.x0; });
  per_axis("v", [](const Scenario& x) { return x.leader.v0; });
  per_axis_signal("input", [](const Scenario& x) -> const Signal& { return x.leader.input; });
  per_axis_opt("u_max", [](const Scenario& x) { return x.leader.u_max; });
  e << YAML::EndMap;
  e << YAML::Key << "followers" << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < s.followers.size(); ++i) {
    const auto f = [i](const Scenario& x) -> const FollowerSpec& { return x.followers[i]; };
    e << YAML::BeginMap;
    per_axis("x", [&](const Scenario& x) { return f(x).x0; });
    per_axis("v", [&](const Scenario& x) { return f(x).v0; });
    per_axis("xhat", [&](const Scenario& x) { return f(x).xhat0; });
    per_axis("vhat", [&](const Scenario& x) { return f(x).vhat0; });
    per_axis_signal("disturbance", [&](const Scenario& x) -> const Signal& { return f(x).disturbance; });
    per_axis_opt("delta", [&](const Scenario& x) { return f(x).delta; });
    bool formation = false;
    for (const Scenario& x : axes) formation = formation || f(x).offset != 0.0;
    if (formation) per_axis("offset", [&](const Scenario& x) { return f(x).offset; });
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "graph" << YAML::Value << YAML::BeginMap;
  if (s.graph.directed) e << YAML::Key << "directed" << YAML::Value << true;
  e << YAML::Key << "edges" << YAML::Value << YAML::BeginSeq;
  for (const auto& ed : s.graph.edges) e << YAML::Flow << YAML::BeginSeq << ed.i << ed.j << ed.weight << YAML::EndSeq;
  e << YAML::EndSeq << YAML::Key << "leader_links" << YAML::Value << YAML::BeginMap;
  for (int i = 0; i < s.graph.n; ++i) {
    if (s.graph.leader_links[i] != 0.0) e << YAML::Key << (i + 1) << YAML::Value << s.graph.leader_links[i];
  }
  e << YAML::EndMap;
  if (!s.graph.schedule.empty()) {
    e << YAML::Key << "schedule" << YAML::Value << YAML::BeginSeq;
    for (const GraphPhase& p : s.graph.schedule) {
      e << YAML::BeginMap;
      KV(e, "from", p.from);
      e << YAML::Key << "edges" << YAML::Value << YAML::BeginSeq;
      for (const auto& ed : p.edges) e << YAML::Flow << YAML::BeginSeq << ed.i << ed.j << ed.weight << YAML::EndSeq;
      e << YAML::EndSeq << YAML::Key << "leader_links" << YAML::Value << YAML::BeginMap;
      for (int i = 0; i < s.graph.n; ++i) {
        if (p.leader_links[i] != 0.0) e << YAML::Key << (i + 1) << YAML::Value << p.leader_links[i];
      }
      e << YAML::EndMap << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  e << YAML::EndMap;
  const ObserverSpec& o = s.observer;
  e << YAML::Key << "observer" << YAML::Value << YAML::BeginMap;
  KV(e, "alpha", o.rho.alpha);
  KV(e, "beta", o.rho.beta);
  KV(e, "p", o.rho.p);
  KV(e, "q", o.rho.q);
  KV(e, "k", o.rho.k);
  KV(e, "deadline_velocity", o.deadline_velocity);
  KV(e, "deadline_position", o.deadline_position);
  KV(e, "zeta_x", o.zeta_x);
  KVOpt(e, "kappa_x", o.kappa_x);
  KVOpt(e, "kappa_v", o.kappa_v);
  KVOpt(e, "zeta_v", o.zeta_v);
  e << YAML::EndMap;
  const ControllerSpec& c = s.controller;
  e << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  KV(e, "alpha1", c.alpha1);
  KV(e, "beta1", c.beta1);
  KV(e, "alpha2", c.rho2.alpha);
  KV(e, "beta2", c.rho2.beta);
  KV(e, "p", c.rho2.p);
  KV(e, "q", c.rho2.q);
  KV(e, "k", c.rho2.k);
  KV(e, "T1", c.that_c1);
  KV(e, "T2", c.that_c2);
  KVOpt(e, "zeta", c.zeta);
  KV(e, "start", c.start);
  e << YAML::EndMap;
  const NonAutonomousSpec& na = s.non_autonomous;
  e << YAML::Key << "non_autonomous" << YAML::Value << YAML::BeginMap;
  KV(e, "design", na.design == NonAutonomousDesign::kPaper ? "paper" : "corrected");
  e << YAML::Key << "alpha_hat" << YAML::Value << YAML::Flow << YAML::BeginSeq << na.alpha_hat[0] << na.alpha_hat[1]
    << na.alpha_hat[2] << YAML::EndSeq;
  e << YAML::Key << "T" << YAML::Value << YAML::Flow << YAML::BeginSeq << na.horizon[0] << na.horizon[1]
    << na.horizon[2] << YAML::EndSeq;
  KVOpt(e, "Tc3", na.tc3);
  KV(e, "t0", na.t0);
  e << YAML::EndMap;
  const SimulationSpec& sim = s.simulation;
  e << YAML::Key << "simulation" << YAML::Value << YAML::BeginMap;
  KV(e, "dt", sim.dt);
  KVOpt(e, "period", sim.period);
  KV(e, "duration", sim.duration);
  KV(e, "tolerance", sim.tolerance);
  if (sim.tolerance_observer_velocity || sim.tolerance_observer_position || sim.tolerance_tracking) {
    e << YAML::Key << "tolerances" << YAML::Value << YAML::BeginMap;
    KVOpt(e, "observer_velocity", sim.tolerance_observer_velocity);
    KVOpt(e, "observer_position", sim.tolerance_observer_position);
    KVOpt(e, "tracking", sim.tolerance_tracking);
    e << YAML::EndMap;
  }
  KV(e, "sample_period", sim.sample_period);
  KVOpt(e, "steady_from", sim.steady_from);
  KV(e, "scheme", SchemeName(sim.scheme));
  e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace ftc
