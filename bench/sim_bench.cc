// In-process simulator throughput: agent-steps per second (one core) for random connected
// graphs of N followers, forward Euler and the implicit scheme, metrics on every period
// (what `ftc simulate` does, without the CSV).
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/simulator.h"

namespace {

class MetricsOnly : public ftc::StepSink {
 public:
  explicit MetricsOnly(double tol) : metrics(tol, tol, tol, 1e9) {}
  void OnStep(const ftc::StepRecord& r) override { metrics.Add(r); }
  ftc::RunMetrics metrics;
};

double Measure(int n, ftc::Scheme scheme, double target_agent_steps) {
  ftc::Scenario s = ftc::PaperExample();
  s.graph = ftc::RandomConnectedGraph(n, n / 2, std::max(1, n / 10), 42u + static_cast<unsigned>(n));
  s.followers.clear();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int i = 0; i < n; ++i) {
    ftc::FollowerSpec f;
    f.x0 = u(rng);
    f.xhat0 = u(rng);
    f.vhat0 = u(rng);
    f.disturbance = ftc::Signal::Sine(1.0, 40.0, 0.1 * (i + 1));
    f.delta = 1.0;
    s.followers.push_back(f);
  }
  s.simulation.scheme = scheme;
  // The theorem's gains grow with N / lambda_min (1e5..1e7 here): forward Euler would need a
  // tiny step to stay stable. The cost of a step does not depend on the gains, so both schemes
  // run the paper example's gains; Euler at dt = 1e-6, the implicit scheme at h = 1e-3.
  s.observer.kappa_x = 95.49;
  s.observer.kappa_v = 859.37;
  s.observer.zeta_v = 4.0 / 859.37;
  s.simulation.dt = scheme == ftc::Scheme::kImplicit ? 1e-3 : 1e-6;
  s.simulation.duration = target_agent_steps / n * s.simulation.dt;
  const ftc::GraphModel g = ftc::BuildGraphModel(s.graph);
  const ftc::Design d = ftc::ComputeDesign(s, g);
  MetricsOnly sink(1e-3);
  const auto t0 = std::chrono::steady_clock::now();
  const ftc::SimulationResult r = ftc::Simulate(s, d, g, sink);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.completed) std::fprintf(stderr, "N=%d: %s\n", n, r.stop_reason.c_str());
  return static_cast<double>(r.periods) * n / secs;
}

}  // namespace

int main() {
  std::printf("%-8s %-10s %22s\n", "N", "scheme", "agent-steps per second");
  for (int n : {5, 50, 500}) {
    for (auto scheme : {ftc::Scheme::kEuler, ftc::Scheme::kImplicit}) {
      double best = 0.0;
      for (int rep = 0; rep < 3; ++rep) best = std::max(best, Measure(n, scheme, 2e7));
      std::printf("%-8d %-10s %22.3e\n", n, ftc::SchemeName(scheme).c_str(), best);
    }
  }
  return 0;
}
