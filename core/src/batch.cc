#include "ftc/batch.h"

#include "batch_lanes.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "ftc/agent.h"
#include "ftc/metrics.h"
#include "ftc/simulator.h"

// This file is compiled with -O3 -fno-math-errno -ffp-contract=off (core/CMakeLists.txt): the
// lane loops vectorise (sqrt without errno), and no multiply-add is fused, so every lane
// rounds exactly as the scalar laws of agent.cc do.

namespace ftc {

using batch::Block;
using batch::kBlock;
using batch::LocalSumsLanes;
using batch::Problem;
using batch::PsiLanes;
using batch::SignOf;
using batch::StepImplicitLanes;

namespace {

/// Delta_i(tau) = off + (A prim + Q sec) for every lane: the shared part.
struct SharedDisturbance {
  double off = 0.0, prim = 0.0, sec = 0.0;
};

SharedDisturbance Shared(const Signal& sig, double tau) {
  switch (sig.kind) {
    case Signal::Kind::kConstant:
      return {0.0, 1.0, 0.0};
    case Signal::Kind::kSine: {
      const double th = sig.omega * tau + sig.phase;
      return {sig.offset, std::sin(th), std::cos(th)};
    }
    case Signal::Kind::kCosine: {
      const double th = sig.omega * tau + sig.phase;
      return {sig.offset, std::cos(th), std::sin(th)};
    }
    case Signal::Kind::kPiecewise:
      return {0.0, Evaluate(sig, tau), 0.0};
  }
  return {};
}

void LoadBlock(const Problem& p, const std::vector<LaneStart>& lanes, std::size_t first, std::size_t width, Block& b) {
  const int n = p.n;
  b.lanes = static_cast<int>(std::min<std::size_t>(width, lanes.size() - first));
  for (auto* a : {&b.x, &b.v, &b.xh, &b.vh, &b.xh_next, &b.vh_next, &b.u, &b.amp, &b.quad}) {
    a->assign(static_cast<std::size_t>(n) * kBlock, 0.0);
  }
  for (int l = 0; l < kBlock; ++l) {
    // Lanes past the end repeat the last one (computed, never reported).
    const LaneStart& ls = lanes[first + static_cast<std::size_t>(std::min(l, b.lanes - 1))];
    b.x0[l] = ls.leader_x;
    b.v0[l] = ls.leader_v;
    b.diverged[l] = -1;
    b.exceed_v[l] = b.exceed_x[l] = b.exceed_e[l] = -1;
    for (int i = 0; i < n; ++i) {
      const std::size_t at = static_cast<std::size_t>(i) * kBlock + static_cast<std::size_t>(l);
      const auto ii = static_cast<std::size_t>(i);
      b.x[at] = ls.x[ii];
      b.v[at] = ls.v[ii];
      b.xh[at] = ls.xhat[ii];
      b.vh[at] = ls.vhat[ii];
      b.amp[at] = ls.amplitude[ii];
      b.quad[at] = ls.quadrature[ii];
    }
  }
}

/// Observer, scheme A (ObserverStepEuler of observer.cc) for follower i.
[[gnu::always_inline]] inline void ObserveEulerLanes(const Problem& p, const FollowerConfig& c, std::size_t i, Block& b,
                                                     const GainSample& rho) {
  double sx[kBlock], sv[kBlock], e1[kBlock], e2[kBlock], a1[kBlock], a2[kBlock], p1[kBlock], p2[kBlock], tmp[kBlock];
  LocalSumsLanes(c, b, sx, sv);
  const double d = p.degree[i];
  const double* xh = &b.xh[i * kBlock];
  const double* vh = &b.vh[i * kBlock];
  FTC_LANES e1[l] = sx[l] - d * xh[l];
  FTC_LANES e2[l] = sv[l] - d * vh[l];
  FTC_LANES a1[l] = std::fabs(e1[l]);
  FTC_LANES a2[l] = std::fabs(e2[l]);
  PsiLanes(c.observer.psi, a1, p1, tmp);
  PsiLanes(c.observer.psi, a2, p2, tmp);
  const ObserverGains& g = c.observer;
  const double h = p.h;
  double* xn = &b.xh_next[i * kBlock];
  double* vn = &b.vh_next[i * kBlock];
  FTC_LANES xn[l] = xh[l] + h * (vh[l] + g.kappa_x * (rho.rho2 * p1[l] + g.zeta_x) * SignOf(e1[l]));
  FTC_LANES vn[l] = vh[l] + h * (g.kappa_v * (rho.rho1 * p2[l] + g.zeta_v) * SignOf(e2[l]));
}

/// Controller, explicit law (ControlLaw / Upsilon of controller.cc) for follower i.
[[gnu::always_inline]] inline void ControlEulerLanes(const FollowerConfig& c, std::size_t i, Block& b,
                                                     const GainSample& rho) {
  double ex[kBlock], ev[kBlock], es[kBlock], sg[kBlock], as[kBlock], p2[kBlock], tmp[kBlock];
  const double* x = &b.x[i * kBlock];
  const double* v = &b.v[i * kBlock];
  const double* xh = &b.xh[i * kBlock];
  const double* vh = &b.vh[i * kBlock];
  double* u = &b.u[i * kBlock];
  const ControllerGains& k = c.controller;
  const bool plain = rho.rho3 == 1.0 && rho.rho3_dot == 0.0;  // eq. (47) reduces to eq. (34)
  const double r3 = rho.rho3;
  const double d = c.offset;  // formation offset: x_i - d_i for x_i (FollowerControl)
  FTC_LANES ex[l] = (x[l] - d) - xh[l];
  FTC_LANES ev[l] = v[l] - vh[l];
  if (plain) {
    FTC_LANES es[l] = ev[l];
  } else {
    FTC_LANES es[l] = ev[l] / r3;
  }
  // sigma = e_v + [[e_v]^2 + c1 (alpha1 e_x + beta1 e_x^3)]^(1/2), eq. (35)
  FTC_LANES {
    const double y = es[l] * std::fabs(es[l]) + k.c1 * (k.alpha1 * ex[l] + k.beta1 * ex[l] * ex[l] * ex[l]);
    sg[l] = es[l] + SignOf(y) * std::sqrt(std::fabs(y));
  }
  FTC_LANES as[l] = std::fabs(sg[l]);
  PsiLanes(k.psi2, as, p2, tmp);
  // upsilon = -[G2 Psi2(|sigma|) + (c1/2)(alpha1 + 3 beta1 e_x^2) + zeta_i] sign(sigma), eq. (34)
  FTC_LANES tmp[l] = -(k.g2 * p2[l] + 0.5 * k.c1 * (k.alpha1 + 3.0 * k.beta1 * ex[l] * ex[l]) + k.zeta) * SignOf(sg[l]);
  if (plain) {
    FTC_LANES u[l] = tmp[l];
  } else {
    const double r3sq = r3 * r3;
    const double gain = rho.rho3_dot / r3;
    FTC_LANES u[l] = r3sq * tmp[l] + gain * ev[l];
  }
}

/// Errors, divergence and settling meters of period k (RunMetrics::Add, FindDivergence).
[[gnu::always_inline]] inline void MeasureLanes(const Problem& p, Block& b, long long k, double u0) {
  double ev[kBlock], ex[kBlock], pos[kBlock], vel[kBlock];
  unsigned char bad[kBlock];
  const auto sane = [](double a) { return std::fabs(a) <= kDivergenceLimit; };
  const bool u0_bad = !sane(u0);
  FTC_LANES {
    ev[l] = ex[l] = pos[l] = vel[l] = 0.0;
    bad[l] = static_cast<unsigned char>(u0_bad || !sane(b.x0[l]) || !sane(b.v0[l]));
  }
  for (int i = 0; i < p.n; ++i) {
    const std::size_t o = static_cast<std::size_t>(i) * kBlock;
    const double* x = &b.x[o];
    const double* v = &b.v[o];
    const double* xh = &b.xh[o];
    const double* vh = &b.vh[o];
    const double* u = &b.u[o];
    const double d = p.configs[static_cast<std::size_t>(i)].offset;  // ComputeErrors: x_i - d_i - x0
    FTC_LANES {
      ev[l] = std::max(ev[l], std::fabs(vh[l] - b.v0[l]));
      ex[l] = std::max(ex[l], std::fabs(xh[l] - b.x0[l]));
      pos[l] = std::max(pos[l], std::fabs(x[l] - d - b.x0[l]));
      vel[l] = std::max(vel[l], std::fabs(v[l] - b.v0[l]));
      bad[l] =
          static_cast<unsigned char>(bad[l] | !sane(x[l]) | !sane(v[l]) | !sane(xh[l]) | !sane(vh[l]) | !sane(u[l]));
    }
  }
  FTC_LANES {
    const bool alive_before = b.diverged[l] < 0;
    if (alive_before && bad[l] != 0) b.diverged[l] = k;
    const bool alive = b.diverged[l] < 0;
    const double track = std::max(pos[l], vel[l]);
    b.exceed_v[l] = (alive && !(ev[l] <= p.tol_v)) ? k : b.exceed_v[l];
    b.exceed_x[l] = (alive && !(ex[l] <= p.tol_x)) ? k : b.exceed_x[l];
    b.exceed_e[l] = (alive && !(track <= p.tol_e)) ? k : b.exceed_e[l];
  }
}

/// The plant over one period (PlantAdvance of agent.cc): the leader, then every follower.
[[gnu::always_inline]] inline void AdvanceLanes(const Problem& p, Block& b, double t, double u0) {
  const double dt = p.h / p.substeps;
  const double u0_eff = u0 + 0.0;  // PlantAdvance adds the absent disturbance, 0.0
  for (int m = 0; m < p.substeps; ++m) {
    FTC_LANES {
      const double x_next = b.x0[l] + dt * b.v0[l];
      b.v0[l] = b.v0[l] + dt * u0_eff;
      b.x0[l] = x_next;
    }
  }
  for (int i = 0; i < p.n; ++i) {
    const std::size_t o = static_cast<std::size_t>(i) * kBlock;
    double* x = &b.x[o];
    double* v = &b.v[o];
    const double* u = &b.u[o];
    const double* amp = &b.amp[o];
    const double* quad = &b.quad[o];
    const Signal& sig = p.s->followers[static_cast<std::size_t>(i)].disturbance;
    for (int m = 0; m < p.substeps; ++m) {
      const SharedDisturbance sd = Shared(sig, t + m * dt);
      FTC_LANES {
        const double delta = sd.off + (amp[l] * sd.prim + quad[l] * sd.sec);
        const double x_next = x[l] + dt * v[l];
        v[l] = v[l] + dt * (u[l] + delta);
        x[l] = x_next;
      }
    }
  }
}

/// Runs one block over the whole horizon. Cloned for AVX-512, AVX2 and the baseline; the
/// loader picks the widest the CPU has (the results are the same bits on each).
#if defined(__x86_64__) && !defined(FTC_NO_TARGET_CLONES)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void RunBlock(const Problem& p, Block& b, const std::atomic<bool>* stop) {
  const Scenario& s = *p.s;
  const bool implicit = s.simulation.scheme == Scheme::kImplicit;
  const double start = s.controller.start;
  for (long long k = 0; k <= p.steps; ++k) {
    const double t = static_cast<double>(k) * p.h;
    const double u0 = LeaderInput(s, t);
    const GainSample rho = p.configs.front().schedule.At(t);
    for (int i = 0; i < p.n; ++i) {
      const FollowerConfig& c = p.configs[static_cast<std::size_t>(i)];
      const auto ii = static_cast<std::size_t>(i);
      if (implicit) {
        StepImplicitLanes(p, c, ii, b, t, rho);
        continue;
      }
      ObserveEulerLanes(p, c, ii, b, rho);
      if (t < start) {
        double* u = &b.u[ii * kBlock];
        FTC_LANES u[l] = 0.0;
      } else {
        ControlEulerLanes(c, ii, b, rho);
      }
    }
    MeasureLanes(p, b, k, u0);
    if (k == p.steps) break;
    if ((k & 1023) == 0 && stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    bool any_alive = false;
    for (int l = 0; l < b.lanes; ++l) any_alive = any_alive || b.diverged[l] < 0;
    if (!any_alive) break;
    AdvanceLanes(p, b, t, u0);
    b.xh.swap(b.xh_next);
    b.vh.swap(b.vh_next);
  }
}

LaneStart StoreLane(const Problem& p, const Block& b, int l, const LaneStart& start) {
  LaneStart e = start;
  e.leader_x = b.x0[l];
  e.leader_v = b.v0[l];
  for (int i = 0; i < p.n; ++i) {
    const std::size_t at = static_cast<std::size_t>(i) * kBlock + static_cast<std::size_t>(l);
    const auto ii = static_cast<std::size_t>(i);
    e.x[ii] = b.x[at];
    e.v[ii] = b.v[at];
    e.xhat[ii] = b.xh[at];
    e.vhat[ii] = b.vh[at];
  }
  return e;
}

std::optional<double> SettlingOf(long long last_exceed, long long steps, double h) {
  if (last_exceed == steps) return std::nullopt;
  return static_cast<double>(last_exceed + 1) * h;
}

}  // namespace

LaneStart ScenarioLane(const Scenario& s) {
  LaneStart l;
  l.leader_x = s.leader.x0;
  l.leader_v = s.leader.v0;
  for (const FollowerSpec& f : s.followers) {
    l.x.push_back(f.x0);
    l.v.push_back(f.v0);
    l.xhat.push_back(f.xhat0);
    l.vhat.push_back(f.vhat0);
    const Signal& d = f.disturbance;
    switch (d.kind) {
      case Signal::Kind::kConstant:
        l.amplitude.push_back(d.value);
        l.quadrature.push_back(0.0);
        break;
      case Signal::Kind::kSine:
      case Signal::Kind::kCosine:
        l.amplitude.push_back(d.amplitude);
        l.quadrature.push_back(d.quadrature);
        break;
      case Signal::Kind::kPiecewise:
        l.amplitude.push_back(1.0);
        l.quadrature.push_back(0.0);
        break;
    }
  }
  return l;
}

Scenario LaneScenario(const Scenario& s, const LaneStart& lane) {
  Scenario out = s;
  out.leader.x0 = lane.leader_x;
  out.leader.v0 = lane.leader_v;
  for (std::size_t i = 0; i < out.followers.size(); ++i) {
    FollowerSpec& f = out.followers[i];
    f.x0 = lane.x[i];
    f.v0 = lane.v[i];
    f.xhat0 = lane.xhat[i];
    f.vhat0 = lane.vhat[i];
    Signal& d = f.disturbance;
    if (d.kind == Signal::Kind::kConstant) {
      d.value = lane.amplitude[i];
    } else if (d.kind == Signal::Kind::kSine || d.kind == Signal::Kind::kCosine) {
      d.amplitude = lane.amplitude[i];
      d.quadrature = lane.quadrature[i];
    }
  }
  return out;
}

namespace {

/// A lane's result from Simulate (the scalar loop `ftc simulate` runs): the settling meters
/// of RunMetrics and the last record.
class LaneSink : public StepSink {
 public:
  explicit LaneSink(const Problem& p) : metrics_(p.tol_v, p.tol_x, p.tol_e, 0.0) {
    metrics_.Offsets(FormationOffsets(*p.s));
  }
  void OnStep(const StepRecord& r) override {
    metrics_.Add(r);
    last_.leader_x = r.x0;
    last_.leader_v = r.v0;
    last_.x.assign(r.x, r.x + r.n);
    last_.v.assign(r.v, r.v + r.n);
    last_.xhat.assign(r.xhat, r.xhat + r.n);
    last_.vhat.assign(r.vhat, r.vhat + r.n);
  }
  [[nodiscard]] const RunMetrics& metrics() const { return metrics_; }
  [[nodiscard]] const LaneStart& last() const { return last_; }

 private:
  RunMetrics metrics_;
  LaneStart last_;
};

/// One lane alone: Simulate is several times faster than a block that holds one lane (a lane
/// does not fill the vector width), and its result is the lane's, bit for bit
/// (core/tests/batch_test.cc). A lane that diverges is flagged at the period Simulate stops at.
LaneResult SimulateLane(const Problem& p, const Design& d, const GraphModel& g, const LaneStart& lane,
                        const std::atomic<bool>* stop) {
  const Scenario s = LaneScenario(*p.s, lane);
  LaneSink sink(p);
  const SimulationResult r = Simulate(s, d, g, sink, [stop] { return stop != nullptr && stop->load(); });
  LaneResult out;
  out.end = sink.last();
  out.end.amplitude = lane.amplitude;
  out.end.quadrature = lane.quadrature;
  if (!r.completed) {
    out.diverged_period = r.periods;  // records 0..k-1 were delivered
    return out;
  }
  const double h = p.h;
  out.observer_velocity = sink.metrics().observer_velocity().Time(h);
  out.observer_position = sink.metrics().observer_position().Time(h);
  out.tracking = sink.metrics().tracking().Time(h);
  return out;
}

}  // namespace

std::vector<LaneResult> SimulateBatch(const Scenario& s, const Design& d, const GraphModel& g,
                                      const std::vector<LaneStart>& lanes, const BatchOptions& options) {
  Problem p;
  p.s = &s;
  p.n = g.n;
  p.h = s.Period();
  p.substeps = s.SubSteps();
  p.steps = s.Steps();
  p.tol_v = s.simulation.tolerance_observer_velocity.value_or(s.simulation.tolerance);
  p.tol_x = s.simulation.tolerance_observer_position.value_or(s.simulation.tolerance);
  p.tol_e = s.simulation.tolerance_tracking.value_or(s.simulation.tolerance);
  for (int i = 1; i <= g.n; ++i) {
    p.configs.push_back(MakeFollowerConfig(s, d, g, i));
    const FollowerConfig& c = p.configs.back();
    double deg = 0.0;
    for (const Neighbour& m : c.neighbours) deg += m.weight;
    if (c.b > 0.0) deg += c.b;
    p.degree.push_back(deg);
  }
  std::vector<LaneResult> results(lanes.size());
  if (lanes.empty() || g.n == 0) return results;
  if (lanes.size() == 1) {
    results[0] = SimulateLane(p, d, g, lanes[0], options.stop);
    return results;
  }
  if (!s.graph.schedule.empty()) {
    // A switching graph: the blocks' lanes hold one graph, so each lane runs on Simulate (the
    // same bits, at the scalar simulator's speed), lanes shared out over the threads.
    std::atomic<std::size_t> next_lane{0};
    auto lane_worker = [&] {
      for (std::size_t l = next_lane++; l < lanes.size(); l = next_lane++)
        results[l] = SimulateLane(p, d, g, lanes[l], options.stop);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::min<int>(options.threads, static_cast<int>(lanes.size())); ++t)
      pool.emplace_back(lane_worker);
    lane_worker();
    for (std::thread& t : pool) t.join();
    return results;
  }
  // Blocks of kBlock lanes; the implicit scheme's Newton iterations run only over the groups of
  // lanes a block holds (batch_implicit.cc), so a few lanes are spread over every thread in
  // short blocks (a multiple of 8).
  const std::size_t threads_wanted = static_cast<std::size_t>(std::max(1, options.threads));
  std::size_t width = kBlock;
  if (s.simulation.scheme == Scheme::kImplicit) {
    const std::size_t share = (lanes.size() + 4 * threads_wanted - 1) / (4 * threads_wanted);
    width = std::clamp<std::size_t>((share + 7) / 8 * 8, 8, kBlock);
  }
  const std::size_t blocks = (lanes.size() + width - 1) / width;
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    Block b;
    for (std::size_t blk = next++; blk < blocks; blk = next++) {
      const std::size_t first = blk * width;
      LoadBlock(p, lanes, first, width, b);
      RunBlock(p, b, options.stop);
      for (int l = 0; l < b.lanes; ++l) {
        LaneResult& r = results[first + static_cast<std::size_t>(l)];
        r.end = StoreLane(p, b, l, lanes[first + static_cast<std::size_t>(l)]);
        r.diverged_period = b.diverged[l];
        if (r.diverged_period >= 0) continue;
        r.observer_velocity = SettlingOf(b.exceed_v[l], p.steps, p.h);
        r.observer_position = SettlingOf(b.exceed_x[l], p.steps, p.h);
        r.tracking = SettlingOf(b.exceed_e[l], p.steps, p.h);
      }
    }
  };
  const int threads = std::max(1, std::min<int>(options.threads, static_cast<int>(blocks)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  return results;
}

}  // namespace ftc
