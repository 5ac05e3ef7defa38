#pragma once
// `ftc verify`: how tight are the fixed-time bounds (Theorems 3, 4 and 5) over many initial
// conditions? Pure parts: the sampling distribution, the runs (batch.h), the statistics.
//
// Sampling (docs/verify.md): sample j of seed S draws every initial state (the leader's x0, v0,
// and each follower's x_i, v_i, xhat_i, vhat_i) as  sign * 10^u,  u uniform in
// [log10 m_min, log10 m_max], the sign + or - with probability 1/2 each; and each follower's
// disturbance within its declared delta_i: a sine/cosine of amplitude R uniform in
// [0, delta_i - |offset|] and phase shift psi uniform in [0, 2 pi); a constant uniform in
// [-delta_i, delta_i]; a piecewise signal as declared. Every number is a pure function of
// (S, j, which number) through splitmix64: a sample does not depend on the thread count, the
// shard or the other samples.
//
// Scheme: each sample runs with the scenario's scheme. Forward Euler diverges from large
// starts (the q = 3 terms make the laws stiff in proportion to the magnitude); a lane that
// diverges under Euler is run again with the implicit scheme (B*/C-ff, docs/sampled-data.md)
// at the same period, and the outcome says so. No divergence is reported as "not settled".

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ftc/batch.h"
#include "ftc/design.h"
#include "ftc/scenario.h"

namespace ftc {

struct SampleDistribution {
  std::uint64_t seed = 1;
  double min_magnitude = 1e-3;  ///< smallest |state| drawn (> 0)
  double max_magnitude = 1e4;   ///< largest |state| drawn (>= min_magnitude)
};

/// Sample `index` of the distribution for scenario s, whose declared bounds delta_i are d.delta.
LaneStart DrawSample(const Scenario& s, const Design& d, const SampleDistribution& dist, std::uint64_t index);

/// max |state| of a start: the magnitude the figures put on their axis.
double StartMagnitude(const LaneStart& l);

/// The three settling times, in the order verify reports them.
enum class Metric { kObserverVelocity, kObserverPosition, kTracking };
constexpr Metric kMetrics[] = {Metric::kObserverVelocity, Metric::kObserverPosition, Metric::kTracking};
std::string MetricName(Metric m);  ///< "observer_velocity", "observer_position", "tracking"
std::optional<double> SettlingOf(const LaneResult& r, Metric m);
double BoundOf(const SettlingBounds& b, Metric m);

/// One sample's run.
struct SampleOutcome {
  std::uint64_t index = 0;
  double magnitude = 0.0;
  Scheme scheme = Scheme::kEuler;  ///< the scheme whose result this is
  long long euler_diverged = -1;   ///< the period Euler diverged at, when it was run again implicitly
  LaneResult result;
};

/// Runs the lanes on scenario s (its protocol, scheme, period, horizon, tolerances) with
/// `threads` threads: each with s's scheme, and a lane that diverges under forward Euler again
/// with the implicit scheme (docs/verify.md). Outcome j is lane j's (index j, its magnitude);
/// agent_steps (when given) counts the steps run, reruns included.
std::vector<SampleOutcome> RunLanes(const Scenario& s, const Design& d, const GraphModel& g,
                                    const std::vector<LaneStart>& lanes, int threads, long long* agent_steps,
                                    const std::atomic<bool>* stop = nullptr);

/// RunLanes on samples [first, first + count) of the distribution (DrawSample), indexed so.
std::vector<SampleOutcome> RunSamples(const Scenario& s, const Design& d, const GraphModel& g,
                                      const SampleDistribution& dist, std::uint64_t first, std::uint64_t count,
                                      int threads, long long* agent_steps, const std::atomic<bool>* stop = nullptr);

/// Statistics of one settling time over the outcomes. A sample that did not settle (or that
/// diverged under both schemes) ranks above every settled one: the quantiles that fall on it,
/// and then `worst`, are empty.
struct MetricStats {
  double bound = 0.0;
  std::optional<double> worst, p50, p90, p99;
  std::uint64_t argmax = 0;  ///< the sample index of the worst (the first, if tied)
  long long settled = 0;
  long long not_settled = 0;  ///< includes diverged
  long long exceeded = 0;     ///< Exceeds(): after the bound, or not by a horizon past it
};

/// Whether a settling time exceeds the bound: settled after it, or not settled by a horizon
/// that reaches past it (a horizon shorter than the bound cannot tell).
bool Exceeds(const std::optional<double>& settling, double bound, double horizon);

MetricStats Summarize(const std::vector<SampleOutcome>& outcomes, Metric m, double bound, double horizon);

}  // namespace ftc
