// Batched engine throughput (core/include/ftc/batch.h): agent-steps per second at batch sizes
// B = 1, 64, 1024, 16384 on 1 and 2 threads, forward Euler and the implicit scheme, beside the
// scalar simulator (`ftc simulate`'s loop with metrics) on the same scenario, in one run.
// The paper's example (N = 5, its gains and exponents p = 1.5, q = 3, k = 1/2), starts of
// |state| <= 20 drawn with a fixed seed, disturbances of random phase.
//
// Usage: ftc-bench-batch [agent-steps per measurement, default 1e8]
// Prints one line per measurement: scheme, B, threads, agent-steps/s, ratio to the scalar
// simulator measured in the same run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "ftc/batch.h"
#include "ftc/simulator.h"

namespace {

using Clock = std::chrono::steady_clock;

std::vector<ftc::LaneStart> Lanes(const ftc::Scenario& s, int count) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> state(-20.0, 20.0), unit(0.0, 1.0);
  std::vector<ftc::LaneStart> lanes;
  for (int l = 0; l < count; ++l) {
    ftc::LaneStart ls = ftc::ScenarioLane(s);
    for (std::size_t i = 0; i < ls.x.size(); ++i) {
      ls.x[i] = state(rng);
      ls.xhat[i] = state(rng);
      ls.vhat[i] = state(rng);
      const double psi = 2.0 * M_PI * unit(rng);
      ls.amplitude[i] = std::cos(psi);
      ls.quadrature[i] = std::sin(psi);
    }
    lanes.push_back(ls);
  }
  return lanes;
}

ftc::Scenario Sized(ftc::Scheme scheme, double lane_agents, double agent_steps) {
  ftc::Scenario s = ftc::PaperExample();
  s.simulation.scheme = scheme;
  const double periods = std::max(20.0, agent_steps / lane_agents);
  s.simulation.duration = periods * s.Period();
  return s;
}

double BatchRate(ftc::Scheme scheme, int lanes, int threads, double agent_steps) {
  const ftc::Scenario s = Sized(scheme, 5.0 * lanes, agent_steps);
  const ftc::GraphModel g = ftc::BuildGraphModel(s.graph);
  const ftc::Design d = ftc::ComputeDesign(s, g);
  const std::vector<ftc::LaneStart> starts = Lanes(s, lanes);
  ftc::BatchOptions o;
  o.threads = threads;
  const auto t0 = Clock::now();
  const std::vector<ftc::LaneResult> r = ftc::SimulateBatch(s, d, g, starts, o);
  const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  for (const auto& lr : r) {
    if (lr.diverged_period >= 0) std::fprintf(stderr, "a lane diverged (period %lld)\n", lr.diverged_period);
  }
  return static_cast<double>(lanes) * 5.0 * static_cast<double>(s.Steps() + 1) / secs;
}

class MetricsOnly : public ftc::StepSink {
 public:
  explicit MetricsOnly(double tol) : metrics(tol, tol, tol, 1e9) {}
  void OnStep(const ftc::StepRecord& r) override { metrics.Add(r); }
  ftc::RunMetrics metrics;
};

double ScalarRate(ftc::Scheme scheme, double agent_steps) {
  const ftc::Scenario s = Sized(scheme, 5.0, agent_steps);
  const ftc::GraphModel g = ftc::BuildGraphModel(s.graph);
  const ftc::Design d = ftc::ComputeDesign(s, g);
  MetricsOnly sink(1e-3);
  const auto t0 = Clock::now();
  const ftc::SimulationResult r = ftc::Simulate(s, d, g, sink);
  const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  return static_cast<double>(r.periods) * 5.0 / secs;
}

}  // namespace

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 1e8;
  if (!(budget >= 1e5)) {
    std::fprintf(stderr, "usage: ftc-bench-batch [agent-steps per measurement >= 1e5]\n");
    return 2;
  }
  std::printf("%-9s %-7s %-8s %16s %10s\n", "scheme", "B", "threads", "agent-steps/s", "vs scalar");
  for (auto scheme : {ftc::Scheme::kEuler, ftc::Scheme::kImplicit}) {
    // The implicit scheme costs ~10x more per step: a tenth of the budget keeps each line short.
    const double work = scheme == ftc::Scheme::kEuler ? budget : budget / 10.0;
    const double scalar = ScalarRate(scheme, work / 4.0);
    std::printf("%-9s %-7s %-8d %16.3e %10.2f\n", ftc::SchemeName(scheme).c_str(), "scalar", 1, scalar, 1.0);
    for (int lanes : {1, 64, 1024, 16384}) {
      for (int threads : {1, 2}) {
        const double w = lanes == 1 ? work / 4.0 : work;
        const double rate = BatchRate(scheme, lanes, threads, w);
        std::printf("%-9s %-7d %-8d %16.3e %10.2f\n", ftc::SchemeName(scheme).c_str(), lanes, threads, rate,
                    rate / scalar);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
