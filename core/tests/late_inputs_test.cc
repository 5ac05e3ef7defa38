// The real-time follower's rules for late inputs (LateAcceleration + PredictHeld for the
// leader's state and the neighbours' estimates, CarryOwnPlant for its own plant), run in the
// worst case a loaded machine produces: every input of every follower arrives a whole number
// of periods late, every period. The loop is the simulator's sampled-data loop (FollowerObserve,
// FollowerControl, PlantAdvance, implicit scheme) with each follower's inputs replaced by the
// samples of period k - L carried to t_k the way the real-time loop carries them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "ftc/agent.h"
#include "ftc/graph.h"
#include "ftc/realtime_step.h"
#include "ftc/simulator.h"

namespace ftc {
namespace {

/// The acceleration a late input is carried with, from the one observed over its last two
/// samples and the follower's own (realtime::OwnAcceleration, unclamped).
using AccelerationRule = std::function<double(LateInput, double observed, double own, double u0max)>;

/// How the own plant sample is carried: with the follower's own controls (the real-time rule)
/// or with the acceleration observed over its last two samples (the rule it replaced).
enum class OwnPlantRule { kOwnControls, kObservedAcceleration };

struct LateRules {
  AccelerationRule acceleration;
  OwnPlantRule own_plant;
};

struct LateRun {
  bool diverged = false;
  double diverged_at = 0.0;
  double steady_velocity_error = 0.0;  ///< max |v_i - v0| over the last quarter
};

/// Which periods are late: every one, or a pseudo-random share of them (deterministic).
using LatePeriods = std::function<bool(long long k)>;
const LatePeriods kEveryPeriod = [](long long) { return true; };
LatePeriods RandomShare(unsigned percent) {
  auto state = std::make_shared<unsigned>(12345u);
  return [state, percent](long long) {
    *state = *state * 1103515245u + 12345u;
    return ((*state >> 16) % 100u) < percent;
  };
}

/// The sampled-data loop with every follower input `lag` periods late in the periods `late`
/// says (the samples of period max(0, k - lag), carried to t_k with the given rules).
LateRun RunWithLateInputs(Scenario s, double h, int lag, const LateRules& rules,
                          const LatePeriods& late = kEveryPeriod) {
  s.simulation.period = h;
  s.simulation.scheme = Scheme::kImplicit;
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  const int n = g.n;
  const int substeps = s.SubSteps();
  const long long steps = s.Steps();
  std::vector<FollowerConfig> c;
  for (int i = 1; i <= n; ++i) c.push_back(MakeFollowerConfig(s, d, g, i));
  struct Period {
    std::vector<PlantState> plant;     ///< (x_i, v_i)(t_k)
    std::vector<PlantState> estimate;  ///< (xh_i, vh_i)^k
    PlantState leader;
    std::vector<double> u;  ///< u_i(k), filled once computed
  };
  std::vector<Period> history;
  Period now;
  for (const FollowerSpec& f : s.followers) {
    now.plant.push_back({f.x0, f.v0});
    now.estimate.push_back({f.xhat0, f.vhat0});
  }
  now.leader = {s.leader.x0, s.leader.v0};
  std::vector<realtime::OwnAcceleration> own_a;
  for (const FollowerSpec& f : s.followers) own_a.emplace_back(f.vhat0);
  LateRun run;
  for (long long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * h;
    history.push_back(now);
    const long long available = late(k) ? std::max(0LL, k - lag) : k;
    const auto m = static_cast<std::size_t>(available);  // the period of the samples at hand
    const std::size_t before = m == 0 ? 0 : m - 1;
    const double tau = static_cast<double>(k - static_cast<long long>(m)) * h;
    auto observed = [&](PlantState held, PlantState previous) { return m > 0 ? (held.v - previous.v) / h : 0.0; };
    double own = 0.0;  // follower i's, set in its loop below
    auto carry = [&](LateInput kind, PlantState held, PlantState previous) {
      return PredictHeld(held, rules.acceleration(kind, observed(held, previous), own, d.u0max), tau);
    };
    Period next = now;
    std::vector<double> u(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      own = own_a[ui].Value(h, 1e300);
      std::vector<NeighbourEstimate> nb;
      for (const Neighbour& q : c[ui].neighbours) {
        const auto j = static_cast<std::size_t>(q.j - 1);
        const PlantState p = carry(LateInput::kNeighbourEstimate, history[m].estimate[j], history[before].estimate[j]);
        nb.push_back({q.weight, p.x, p.v});
      }
      FollowerInput in;
      in.own = {now.estimate[ui].x, now.estimate[ui].v};
      in.neighbours = nb.data();
      in.neighbour_count = nb.size();
      in.leader = carry(LateInput::kLeader, history[m].leader, history[before].leader);
      const PlantState own_plant = history[m].plant[ui];
      if (rules.own_plant == OwnPlantRule::kOwnControls) {
        std::vector<double> applied;
        for (std::size_t q = m; q < history.size() - 1; ++q) applied.push_back(history[q].u[ui]);
        in.plant = CarryOwnPlant(own_plant, applied.data(), static_cast<long long>(m), k, h, substeps);
      } else {
        in.plant = PredictHeld(own_plant, observed(own_plant, history[before].plant[ui]), tau);
      }
      const LeaderEstimate e = FollowerObserve(c[ui], in, t, h);
      u[ui] = FollowerControl(c[ui], in, e, t, h);
      next.estimate[ui] = {e.xhat, e.vhat};
      own_a[ui].Push(e.vhat);
      if (!std::isfinite(u[ui]) || std::fabs(u[ui]) > 1e9 || !std::isfinite(e.vhat)) {
        run.diverged = true;
        run.diverged_at = t;
        return run;
      }
      if (t >= 0.75 * s.simulation.duration)
        run.steady_velocity_error = std::max(run.steady_velocity_error, std::fabs(now.plant[ui].v - now.leader.v));
    }
    history.back().u = u;
    if (k == steps) break;
    next.leader = PlantAdvance(now.leader, LeaderInput(s, t), nullptr, t, h, substeps);
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      next.plant[ui] = PlantAdvance(now.plant[ui], u[ui], &s.followers[ui].disturbance, t, h, substeps);
    }
    now = next;
  }
  return run;
}

/// The bench's ring (bench/make_scenario.py): N followers, each with its two neighbours, the
/// leader linked to follower 1, sinusoidal disturbances of amplitude 1.
Scenario Ring(int n, double duration) {
  Scenario s = PaperExample();
  s.graph.n = n;
  s.graph.edges.clear();
  for (int i = 1; i <= n; ++i) s.graph.edges.push_back({i, i % n + 1, 1.0});
  s.graph.leader_links.assign(static_cast<std::size_t>(n), 0.0);
  s.graph.leader_links[0] = 1.0;
  s.followers.clear();
  for (int i = 1; i <= n; ++i) {
    FollowerSpec f;
    f.x0 = i - n / 2.0;
    f.xhat0 = -i / 2.0;
    f.disturbance = Signal::Sine(1.0, 40.0, 0.1 * i);
    f.delta = 1.0;
    s.followers.push_back(f);
  }
  s.simulation.duration = duration;
  return s;
}

Scenario Short(Scenario s, double duration) {
  s.simulation.duration = duration;
  return s;
}

const LateRules kRealtimeRule{
    [](LateInput kind, double a, double own, double u0max) { return LateAcceleration(kind, a, own, u0max); },
    OwnPlantRule::kOwnControls};
/// The rule before OwnAcceleration: a neighbour's estimate with its own observed acceleration,
/// clamped to u0max.
const LateRules kClampedObserved{[](LateInput kind, double a, double, double u0max) {
                                   return kind == LateInput::kLeader ? a : std::clamp(a, -u0max, u0max);
                                 },
                                 OwnPlantRule::kOwnControls};
const LateRules kAccelerationEverywhere{[](LateInput, double a, double, double) { return a; },
                                        OwnPlantRule::kObservedAcceleration};

TEST(LateInputs, TheLeaderKeepsItsAccelerationANeighbourTakesTheOwnBoundedByTheLeaders) {
  EXPECT_EQ(LateAcceleration(LateInput::kLeader, 30.0, 1.0, 4.0), 30.0);
  EXPECT_EQ(LateAcceleration(LateInput::kNeighbourEstimate, 30.0, 3.5, 4.0), 3.5);
  EXPECT_EQ(LateAcceleration(LateInput::kNeighbourEstimate, 1.0, 30.0, 4.0), 4.0);
  EXPECT_EQ(LateAcceleration(LateInput::kNeighbourEstimate, 1.0, -30.0, 4.0), -4.0);
}

// The window: (newest - oldest) / (span h) over the last kWindow periods, clamped; 0 with one
// value. Values of a parabola's velocity v = 3 t (acceleration 3) give 3 exactly once the
// window is full, and the oldest value drops out (a jump before the window is forgotten).
TEST(OwnAcceleration, IsTheVelocityChangeOverTheWindow) {
  const double h = 0.5;
  realtime::OwnAcceleration a(100.0);
  EXPECT_EQ(a.Value(h, 10.0), 0.0);
  a.Push(101.0);
  EXPECT_DOUBLE_EQ(a.Value(h, 10.0), 2.0);  // (101 - 100) / 0.5
  EXPECT_DOUBLE_EQ(a.Value(h, 1.5), 1.5);   // clamped
  for (int m = 0; m <= realtime::OwnAcceleration::kWindow; ++m) a.Push(3.0 * m * h);
  EXPECT_DOUBLE_EQ(a.Value(h, 10.0), 3.0);
  EXPECT_DOUBLE_EQ(a.Value(h, 2.0), 2.0);
}

TEST(LateInputs, TheOwnPlantIsCarriedWithTheOwnControlsLikeThePlantWithoutDisturbance) {
  const double u[3] = {1.5, -2.0, 0.25};
  const double h = 1e-3;
  PlantState expected{0.3, -0.7};
  for (int m = 0; m < 3; ++m) expected = PlantAdvance(expected, u[m], nullptr, (5 + m) * h, h, 4);
  const PlantState got = CarryOwnPlant({0.3, -0.7}, u, 5, 8, h, 4);
  EXPECT_EQ(got.x, expected.x);
  EXPECT_EQ(got.v, expected.v);
  const PlantState same = CarryOwnPlant({0.3, -0.7}, u, 5, 5, h, 4);  // on time: unchanged
  EXPECT_EQ(same.x, 0.3);
  EXPECT_EQ(same.v, -0.7);
}

// One period late everywhere, at 1 kHz and 500 Hz: the real-time rule keeps every loop
// bounded. The error bounds (0.1 m/s on the paper's example, 1 on the ring of 10) only say
// "converged, with the delay's lag"; measured: 0.0030 / 0.0095 m/s on the paper's example and
// 0.037 / 0.15 on the ring (1 kHz / 500 Hz; 0.020 / 0.050 and 0.14 / 0.54 with the clamped
// observed acceleration).
TEST(LateInputs, TheRealtimeRuleStaysStableWhenEveryInputIsAPeriodLate) {
  for (double h : {1e-3, 2e-3}) {
    const LateRun paper = RunWithLateInputs(Short(PaperExample(), 2.0), h, 1, kRealtimeRule);
    EXPECT_FALSE(paper.diverged) << "h = " << h << ": diverged at t = " << paper.diverged_at;
    EXPECT_LT(paper.steady_velocity_error, 0.1) << "h = " << h;
    const LateRun ring = RunWithLateInputs(Ring(10, 2.0), h, 1, kRealtimeRule);
    EXPECT_FALSE(ring.diverged) << "h = " << h << ": diverged at t = " << ring.diverged_at;
    EXPECT_LT(ring.steady_velocity_error, 1.0) << "h = " << h;
  }
}

// Why a neighbour's late estimate is carried with the own acceleration: with every input one
// period late, the clamped acceleration observed over the neighbour's last two samples carries
// its chattering into the sums. The bound (half) is the claim; measured: 0.0030 against 0.020
// m/s at 1 kHz, 0.0095 against 0.050 at 500 Hz.
TEST(LateInputs, TheOwnAccelerationCarriesLateEstimatesBetterThanTheirObservedOne) {
  for (double h : {1e-3, 2e-3}) {
    const LateRun own = RunWithLateInputs(Short(PaperExample(), 2.0), h, 1, kRealtimeRule);
    const LateRun observed = RunWithLateInputs(Short(PaperExample(), 2.0), h, 1, kClampedObserved);
    ASSERT_FALSE(own.diverged || observed.diverged) << "h = " << h;
    EXPECT_LT(own.steady_velocity_error, 0.5 * observed.steady_velocity_error)
        << "h = " << h << ": own " << own.steady_velocity_error << ", observed " << observed.steady_velocity_error;
  }
}

// Why the rule exists: carrying every late input with its observed acceleration (what the
// real-time loop did before) is the predictor 2 v^k - v^{k-1} inside the loops, and it
// diverges within a fraction of a second on the same cases.
TEST(LateInputs, TheAccelerationRuleInsideTheLoopsDiverges) {
  for (double h : {1e-3, 2e-3}) {
    const LateRun paper = RunWithLateInputs(Short(PaperExample(), 1.0), h, 1, kAccelerationEverywhere);
    EXPECT_TRUE(paper.diverged) << "h = " << h;
    EXPECT_LT(paper.diverged_at, 0.5) << "h = " << h;
    const LateRun ring = RunWithLateInputs(Ring(10, 1.0), h, 1, kAccelerationEverywhere);
    EXPECT_TRUE(ring.diverged) << "h = " << h;
  }
}

// A few late samples at random, what a lightly loaded machine gives: on the ring of 10 the
// unclamped rule turns 5 % of late periods into a 15 m/s velocity error (measured 14.9 at
// 1 kHz; at 500 Hz it diverges); the real-time rule stays at 0.057 (measured).
TEST(LateInputs, AFewRandomLateSamplesOnTheRingStayHarmless) {
  const LateRun realtime = RunWithLateInputs(Ring(10, 3.0), 1e-3, 1, kRealtimeRule, RandomShare(5));
  EXPECT_FALSE(realtime.diverged);
  EXPECT_LT(realtime.steady_velocity_error, 0.2);
  const LateRun old = RunWithLateInputs(Ring(10, 3.0), 1e-3, 1, kAccelerationEverywhere, RandomShare(5));
  EXPECT_TRUE(old.diverged || old.steady_velocity_error > 1.0) << old.steady_velocity_error;
}

// On time (lag 0) nothing is carried: the loop above is the simulator's, bit for bit, so the
// late-input cases differ from it only by the lateness.
class SteadyVelocitySink : public StepSink {
 public:
  explicit SteadyVelocitySink(double from) : from_(from) {}
  void OnStep(const StepRecord& r) override {
    if (r.t < from_) return;
    for (int i = 0; i < r.n; ++i) max_error = std::max(max_error, std::fabs(r.v[i] - r.v0));
  }
  double max_error = 0.0;

 private:
  double from_;
};

TEST(LateInputs, WithoutLatenessTheLoopIsTheSimulators) {
  Scenario s = Short(PaperExample(), 1.0);
  const LateRun late = RunWithLateInputs(s, 1e-3, 0, kRealtimeRule);
  s.simulation.period = 1e-3;
  s.simulation.scheme = Scheme::kImplicit;
  const GraphModel g = BuildGraphModel(s.graph);
  SteadyVelocitySink sink(0.75 * s.simulation.duration);
  ASSERT_TRUE(Simulate(s, ComputeDesign(s, g), g, sink).completed);
  EXPECT_FALSE(late.diverged);
  EXPECT_EQ(late.steady_velocity_error, sink.max_error);
}

}  // namespace
}  // namespace ftc
