#include "ftc/verify.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ftc/link_model.h"

namespace ftc {

namespace {

/// Uniform in [0, 1) from the top 53 bits of splitmix64(seed ^ salt, sample, slot).
double Uniform(const SampleDistribution& dist, std::uint64_t sample, std::uint64_t slot) {
  constexpr std::uint64_t kSalt = 0x2545f4914f6cdd1dULL;  // separates these draws from the link model's
  const std::uint64_t h = SplitMix64(SplitMix64(SplitMix64(dist.seed ^ kSalt) ^ sample) ^ slot);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

/// Slot numbers of one sample's draws: two per state (magnitude, sign), then two per follower
/// for the disturbance. Fixed by the follower index, so adding a follower keeps the others'.
std::uint64_t StateSlot(std::size_t follower_plus_one, int which) {
  return 16 * static_cast<std::uint64_t>(follower_plus_one) + static_cast<std::uint64_t>(which);
}

double SignedLogUniform(const SampleDistribution& dist, std::uint64_t sample, std::uint64_t slot) {
  const double lo = std::log10(dist.min_magnitude);
  const double hi = std::log10(dist.max_magnitude);
  const double magnitude = std::pow(10.0, lo + (hi - lo) * Uniform(dist, sample, 2 * slot));
  return Uniform(dist, sample, 2 * slot + 1) < 0.5 ? -magnitude : magnitude;
}

}  // namespace

LaneStart DrawSample(const Scenario& s, const Design& d, const SampleDistribution& dist, std::uint64_t index) {
  LaneStart l = ScenarioLane(s);
  l.leader_x = SignedLogUniform(dist, index, StateSlot(0, 0));
  l.leader_v = SignedLogUniform(dist, index, StateSlot(0, 1));
  for (std::size_t i = 0; i < l.x.size(); ++i) {
    l.x[i] = SignedLogUniform(dist, index, StateSlot(i + 1, 0));
    l.v[i] = SignedLogUniform(dist, index, StateSlot(i + 1, 1));
    l.xhat[i] = SignedLogUniform(dist, index, StateSlot(i + 1, 2));
    l.vhat[i] = SignedLogUniform(dist, index, StateSlot(i + 1, 3));
    const Signal& sig = s.followers[i].disturbance;
    const double delta = i < d.delta.size() ? d.delta[i] : 0.0;
    const double u1 = Uniform(dist, index, 2 * StateSlot(i + 1, 4));
    const double u2 = Uniform(dist, index, 2 * StateSlot(i + 1, 4) + 1);
    if (sig.kind == Signal::Kind::kSine || sig.kind == Signal::Kind::kCosine) {
      // Delta_i = off + R sin(th + psi) = off + R cos psi sin th + R sin psi cos th, |Delta_i| <= delta_i.
      const double r = std::max(0.0, delta - std::fabs(sig.offset)) * u1;
      const double psi = 2.0 * M_PI * u2;
      l.amplitude[i] = r * std::cos(psi);
      l.quadrature[i] = r * std::sin(psi);
    } else if (sig.kind == Signal::Kind::kConstant) {
      l.amplitude[i] = delta * (2.0 * u1 - 1.0);
    }
  }
  return l;
}

double StartMagnitude(const LaneStart& l) {
  double m = std::max(std::fabs(l.leader_x), std::fabs(l.leader_v));
  for (std::size_t i = 0; i < l.x.size(); ++i) {
    m = std::max({m, std::fabs(l.x[i]), std::fabs(l.v[i]), std::fabs(l.xhat[i]), std::fabs(l.vhat[i])});
  }
  return m;
}

std::string MetricName(Metric m) {
  switch (m) {
    case Metric::kObserverVelocity:
      return "observer_velocity";
    case Metric::kObserverPosition:
      return "observer_position";
    case Metric::kTracking:
      return "tracking";
  }
  return "";
}

std::optional<double> SettlingOf(const LaneResult& r, Metric m) {
  switch (m) {
    case Metric::kObserverVelocity:
      return r.observer_velocity;
    case Metric::kObserverPosition:
      return r.observer_position;
    case Metric::kTracking:
      return r.tracking;
  }
  return std::nullopt;
}

double BoundOf(const SettlingBounds& b, Metric m) {
  switch (m) {
    case Metric::kObserverVelocity:
      return b.observer_velocity;
    case Metric::kObserverPosition:
      return b.observer_position;
    case Metric::kTracking:
      return b.tracking;
  }
  return 0.0;
}

std::vector<SampleOutcome> RunLanes(const Scenario& s, const Design& d, const GraphModel& g,
                                    const std::vector<LaneStart>& lanes, int threads, long long* agent_steps,
                                    const std::atomic<bool>* stop) {
  BatchOptions o;
  o.threads = threads;
  o.stop = stop;
  const std::vector<LaneResult> primary = SimulateBatch(s, d, g, lanes, o);
  const long long full = s.Steps() + 1;
  long long steps = 0;
  std::vector<SampleOutcome> out(lanes.size());
  std::vector<LaneStart> again;
  std::vector<std::size_t> again_at;
  for (std::size_t j = 0; j < lanes.size(); ++j) {
    out[j].index = j;
    out[j].magnitude = StartMagnitude(lanes[j]);
    out[j].scheme = s.simulation.scheme;
    out[j].result = primary[j];
    const long long div = primary[j].diverged_period;
    steps += (div >= 0 ? div + 1 : full) * g.n;
    if (div >= 0 && s.simulation.scheme == Scheme::kEuler) {
      again.push_back(lanes[j]);
      again_at.push_back(j);
    }
  }
  if (!again.empty()) {
    Scenario si = s;
    si.simulation.scheme = Scheme::kImplicit;
    const std::vector<LaneResult> second = SimulateBatch(si, d, g, again, o);
    for (std::size_t m = 0; m < again.size(); ++m) {
      SampleOutcome& so = out[again_at[m]];
      so.euler_diverged = so.result.diverged_period;
      so.scheme = Scheme::kImplicit;
      so.result = second[m];
      const long long div = second[m].diverged_period;
      steps += (div >= 0 ? div + 1 : full) * g.n;
    }
  }
  if (agent_steps != nullptr) *agent_steps = steps;
  return out;
}

std::vector<SampleOutcome> RunSamples(const Scenario& s, const Design& d, const GraphModel& g,
                                      const SampleDistribution& dist, std::uint64_t first, std::uint64_t count,
                                      int threads, long long* agent_steps, const std::atomic<bool>* stop) {
  std::vector<LaneStart> lanes;
  lanes.reserve(count);
  for (std::uint64_t j = 0; j < count; ++j) lanes.push_back(DrawSample(s, d, dist, first + j));
  std::vector<SampleOutcome> out = RunLanes(s, d, g, lanes, threads, agent_steps, stop);
  for (std::uint64_t j = 0; j < count; ++j) out[j].index = first + j;
  return out;
}

bool Exceeds(const std::optional<double>& settling, double bound, double horizon) {
  return settling ? *settling > bound : horizon >= bound;
}

MetricStats Summarize(const std::vector<SampleOutcome>& outcomes, Metric m, double bound, double horizon) {
  MetricStats st;
  st.bound = bound;
  constexpr double kNever = std::numeric_limits<double>::infinity();
  std::vector<double> values;
  values.reserve(outcomes.size());
  double worst = -1.0;
  for (const SampleOutcome& o : outcomes) {
    const std::optional<double> t = SettlingOf(o.result, m);
    const double v = t.value_or(kNever);
    values.push_back(v);
    if (t) {
      ++st.settled;
    } else {
      ++st.not_settled;
    }
    if (Exceeds(t, bound, horizon)) ++st.exceeded;
    if (v > worst) {
      worst = v;
      st.argmax = o.index;
    }
  }
  if (values.empty()) return st;
  std::sort(values.begin(), values.end());
  // Nearest rank: the smallest value with at least q of the samples at or below it.
  auto quantile = [&](double q) -> std::optional<double> {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
    const double v = values[std::min(values.size(), std::max<std::size_t>(rank, 1)) - 1];
    if (v == kNever) return std::nullopt;
    return v;
  };
  st.p50 = quantile(0.5);
  st.p90 = quantile(0.9);
  st.p99 = quantile(0.99);
  st.worst = quantile(1.0);
  return st;
}

}  // namespace ftc
