#include "ftc/verify_search.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <nlopt.hpp>

namespace ftc {

namespace {

struct Objective {
  const Scenario* cut = nullptr;  ///< the scenario with its horizon cut
  const Design* d = nullptr;
  const GraphModel* g = nullptr;
  const LaneStart* from = nullptr;
  Metric m = Metric::kTracking;
  double lo = 0.0, hi = 0.0;  ///< log10 of the magnitude range
  int evaluations = 0;
};

double Decode(double z, double lo, double hi) {
  const double mag = std::pow(10.0, lo + (hi - lo) * std::min(1.0, std::fabs(z)));
  return z < 0.0 ? -mag : mag;
}

double Encode(double x, double lo, double hi) {
  const double a = std::clamp((std::log10(std::max(std::fabs(x), 1e-300)) - lo) / (hi - lo), 0.0, 1.0);
  return x < 0.0 ? -a : a;
}

LaneStart DecodeStart(const std::vector<double>& z, const LaneStart& from, double lo, double hi) {
  LaneStart l = from;
  l.leader_x = Decode(z[0], lo, hi);
  l.leader_v = Decode(z[1], lo, hi);
  for (std::size_t i = 0; i < l.x.size(); ++i) {
    l.x[i] = Decode(z[2 + 4 * i], lo, hi);
    l.v[i] = Decode(z[3 + 4 * i], lo, hi);
    l.xhat[i] = Decode(z[4 + 4 * i], lo, hi);
    l.vhat[i] = Decode(z[5 + 4 * i], lo, hi);
  }
  return l;
}

std::vector<double> EncodeStart(const LaneStart& l, double lo, double hi) {
  std::vector<double> z{Encode(l.leader_x, lo, hi), Encode(l.leader_v, lo, hi)};
  for (std::size_t i = 0; i < l.x.size(); ++i) {
    for (double v : {l.x[i], l.v[i], l.xhat[i], l.vhat[i]}) z.push_back(Encode(v, lo, hi));
  }
  return z;
}

/// The settling time of metric m from `lane` on scenario s (RunLanes: Euler, then implicit on
/// divergence); the horizon when it does not settle.
double SettlingTime(const Scenario& s, const Design& d, const GraphModel& g, const LaneStart& lane, Metric m,
                    Scheme* used, bool* settled) {
  const SampleOutcome o = RunLanes(s, d, g, {lane}, 1, nullptr)[0];
  *used = o.scheme;
  const std::optional<double> t = o.result.diverged_period >= 0 ? std::nullopt : SettlingOf(o.result, m);
  *settled = t.has_value();
  return t.value_or(s.simulation.duration);
}

double Evaluate(const std::vector<double>& z, std::vector<double>& /*grad*/, void* data) {
  auto* o = static_cast<Objective*>(data);
  ++o->evaluations;
  Scheme used;
  bool settled;
  return SettlingTime(*o->cut, *o->d, *o->g, DecodeStart(z, *o->from, o->lo, o->hi), o->m, &used, &settled);
}

}  // namespace

SearchResult SearchWorst(const Scenario& s, const Design& d, const GraphModel& g, const SampleDistribution& dist,
                         Metric m, const LaneStart& from, int evaluations, std::uint64_t seed) {
  Objective o;
  Scenario cut = s;
  const double bound = BoundOf(d.bound, m);
  cut.simulation.duration = std::min(s.simulation.duration, std::max(1.25 * bound, bound + 10.0 * s.Period()));
  o.cut = &cut;
  o.d = &d;
  o.g = &g;
  o.from = &from;
  o.m = m;
  o.lo = std::log10(dist.min_magnitude);
  o.hi = std::log10(dist.max_magnitude);
  std::vector<double> z = EncodeStart(from, o.lo, o.hi);
  std::vector<double> grad;
  SearchResult res;
  res.start_value = Evaluate(z, grad, &o);
  double best = res.start_value;
  std::vector<double> best_z = z;
  const unsigned dim = static_cast<unsigned>(z.size());
  nlopt::srand(seed);
  // Global: CRS2 with local mutation (Kaelo and Ali 2006), three quarters of the budget.
  const int global = std::max(0, evaluations * 3 / 4 - 1);
  if (global > static_cast<int>(dim) + 1) {
    nlopt::opt opt(nlopt::GN_CRS2_LM, dim);
    opt.set_lower_bounds(std::vector<double>(dim, -1.0));
    opt.set_upper_bounds(std::vector<double>(dim, 1.0));
    opt.set_max_objective(Evaluate, &o);
    opt.set_maxeval(global);
    opt.set_population(std::max(dim + 2, std::min<unsigned>(10 * (dim + 1), static_cast<unsigned>(global / 2))));
    std::vector<double> x = best_z;
    double f = best;
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {  // nlopt::roundoff_limited and the like: keep what it found
      f = opt.last_optimum_value();
    }
    if (f > best) {
      best = f;
      best_z = x;
    }
  }
  // Local polish: Subplex (Rowan 1990) from the best point, the rest of the budget.
  const int local = evaluations - o.evaluations;
  if (local > 2) {
    nlopt::opt opt(nlopt::LN_SBPLX, dim);
    opt.set_lower_bounds(std::vector<double>(dim, -1.0));
    opt.set_upper_bounds(std::vector<double>(dim, 1.0));
    opt.set_max_objective(Evaluate, &o);
    opt.set_maxeval(local);
    opt.set_initial_step(0.05);
    std::vector<double> x = best_z;
    double f = best;
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {
      f = opt.last_optimum_value();
    }
    if (f > best) {
      best = f;
      best_z = x;
    }
  }
  res.evaluations = o.evaluations;
  res.start = DecodeStart(best_z, from, o.lo, o.hi);
  res.worst = SettlingTime(s, d, g, res.start, m, &res.scheme, &res.settled);  // the full horizon
  return res;
}

}  // namespace ftc
