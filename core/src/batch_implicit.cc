// The implicit scheme of the batched engine (batch.h): observer B* and controller C-ff
// (docs/sampled-data.md) over a block of lanes. Each Newton iteration of the scalar code
// (Resolvent in observer.cc, ControlImplicit in controller.cc) becomes one pass over a group of
// lanes (only the groups that hold real lanes: a short block is not padded here). The
// formulas are implicit_kernels.h's, which the scalar code calls too: a lane whose iteration
// has stopped keeps its value (a select), the others take the scalar loop's step, so every lane
// ends with the scalar result's bits. Compiled like batch.cc: -O3 -fno-math-errno -ffp-contract=off.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "batch_lanes.h"
#include "ftc/controller.h"
#include "ftc/resolvent.h"
#include "implicit_kernels.h"

namespace ftc::batch {

namespace {

// Lanes whose Newton iterations run together. A wide group holds four AVX-512 vectors, whose
// independent dependency chains the core overlaps (8 lanes: 9.1e6, 32: 1.95e7 agent-steps/s on
// one core, bench/batch_bench.cc); a block's last lanes go in narrow groups, so that a short
// batch (verify's explanations) computes few lanes it does not hold.
constexpr int kWide = 32;
constexpr int kNarrow = 8;

#define FTC_GROUP _Pragma("GCC ivdep") _Pragma("GCC unroll 1") for (int l = g0; l < g0 + G; ++l)

template <int G>
[[gnu::always_inline]] inline void PowGroup(const Exponent& e, const double* a, double* out, int g0) {
  PowRange<G>(e, a, out, g0);
}
template <int G>
[[gnu::always_inline]] inline void PsiGroup(const Psi& psi, const double* a, double* out, double* tmp, int g0) {
  PsiRange<G>(psi, a, out, tmp, g0);
}

/// out = CbrtUpper(a) (power.h) for the group's lanes: the iteration for every lane, 0 for
/// a <= 0, and libm's cbrt from 1e300 on (a lane that has diverged), as CbrtUpper does.
template <int G>
[[gnu::always_inline]] inline void CbrtUpperGroup(const double* a, double* out, int g0) {
  std::int64_t huge = 0;
  FTC_GROUP {
    huge += static_cast<std::int64_t>(!(a[l] < 1e300) & (a[l] > 0.0));
    out[l] = a[l] > 0.0 ? CbrtUpperIteration(a[l]) : 0.0;
  }
  if (huge == 0) return;
  for (int l = g0; l < g0 + G; ++l) {
    if (!(a[l] < 1e300)) out[l] = CbrtUpper(a[l]);
  }
}

/// out = UpperPow(e, a) (power.h) for the group's lanes.
template <int G>
[[gnu::always_inline]] inline void UpperPowGroup(const Exponent& e, const double* a, double* out, int g0) {
  if (e.kind() == Exponent::Kind::kOneThird) {
    CbrtUpperGroup<G>(a, out, g0);
  } else {
    PowGroup<G>(e, a, out, g0);
  }
}

/// w = Resolvent(plan, r, c_psi, c_zeta) (observer.cc) for the G lanes from r and w; k_alpha = alpha^k,
/// k_beta = beta^k. Its arrays hold G lanes: the stack of the three inlined resolvents stays in L1.
template <int G>
[[gnu::always_inline]] inline void ResolventGroup(const ResolventPlan& p, const double* r, double c_psi, double c_zeta,
                                                  double k_alpha, double k_beta, double* w) {
  constexpr int g0 = 0;
  double t[G], lo[G], hi[G], big_r[G], tol[G], r_kp[G], lin[G], cap_in[G], cap[G];
  std::int64_t active[G];  // 0 or 1: the width of a double, so that the loops vectorise
  std::int64_t live = 0;
  FTC_GROUP {
    const double abs_r = std::fabs(r[l]);
    active[l] = static_cast<std::int64_t>(!(abs_r <= c_zeta));
    live += active[l];
    big_r[l] = active[l] != 0 ? abs_r - c_zeta : 0.0;
    lin[l] = big_r[l] / (c_psi * k_alpha);
    cap_in[l] = big_r[l] / (c_psi * k_beta);
  }
  if (live == 0) {
    FTC_GROUP w[l] = 0.0;
    return;
  }
  PowGroup<G>(p.kp_exp, big_r, r_kp, g0);
  UpperPowGroup<G>(p.cap_exp, cap_in, cap, g0);
  FTC_GROUP lo[l] = implicit::ResolventS0(r_kp[l], c_psi, lin[l], cap[l]);  // s0, then t0 = s0^(1/m) from above
  if (p.m == 3.0) {
    CbrtUpperGroup<G>(lo, t, g0);
  } else {
    PowGroup<G>(p.s_to_t, lo, t, g0);
    FTC_GROUP t[l] *= 1.0 + 4.0 * implicit::kEps;
  }
  FTC_GROUP {
    lo[l] = 0.0;
    hi[l] = t[l];
    tol[l] = 1e-14 * big_r[l];
  }
  for (int it = 0; it < 200 && live > 0; ++it) {
    double ta[G], tm[G], tbm[G], inner[G], kin[G];
    PowGroup<G>(p.t_a, t, ta, g0);
    PowGroup<G>(p.t_m, t, tm, g0);
    PowGroup<G>(p.t_big_m, t, tbm, g0);
    FTC_GROUP inner[l] = p.alpha + p.beta * tbm[l];
    PowGroup<G>(p.k_exp, inner, kin, g0);
    live = 0;
    FTC_GROUP {
      double dg = 0.0;
      const double gv = implicit::ResolventG(p, c_psi, big_r[l], t[l], ta[l], tm[l], tbm[l], inner[l], kin[l], dg);
      const bool go = implicit::ResolventStep(active[l] != 0, gv, dg, tol[l], t[l], lo[l], hi[l]);
      active[l] = static_cast<std::int64_t>(go);
      live += active[l];
    }
  }
  double ta[G];
  PowGroup<G>(p.t_a, t, ta, g0);
  FTC_GROUP w[l] = !(std::fabs(r[l]) <= c_zeta) ? Sign(r[l]) * ta[l] : 0.0;
}

/// w = Resolvent(plan, r, c_psi, c_zeta) for the block's lanes, c_psi and c_zeta shared by them.
[[gnu::always_inline]] inline void ResolventLanes(const ResolventPlan& p, const double* r, double c_psi, double c_zeta,
                                                  double* w, int lanes) {
  const double k_alpha = p.k_exp.Apply(p.alpha);
  const double k_beta = p.k_exp.Apply(p.beta);
  int g0 = 0;
  for (; g0 + kWide <= lanes; g0 += kWide) ResolventGroup<kWide>(p, r + g0, c_psi, c_zeta, k_alpha, k_beta, w + g0);
  for (; g0 < lanes; g0 += kNarrow) ResolventGroup<kNarrow>(p, r + g0, c_psi, c_zeta, k_alpha, k_beta, w + g0);
}

/// Observer B* (ObserverStepImplicit of observer.cc) for follower i: the new estimates.
[[gnu::always_inline]] inline void ObserveImplicitLanes(const Problem& p, const FollowerConfig& c, std::size_t i,
                                                        Block& b, const GainSample& rho) {
  const ObserverGains& g = c.observer;
  const double h = p.h;
  const double d = p.degree[i];
  const double* xh = &b.xh[i * kBlock];
  const double* vh = &b.vh[i * kBlock];
  double* xn = &b.xh_next[i * kBlock];
  double* vn = &b.vh_next[i * kBlock];
  if (!(d > 0.0)) {  // no input at all: e = 0, pure prediction
    FTC_LANES xn[l] = xh[l] + h * vh[l];
    FTC_LANES vn[l] = vh[l];
    return;
  }
  double sx[kBlock], sv[kBlock], r[kBlock], w[kBlock];
  LocalSumsLanes(c, b, sx, sv);
  const ResolventPlan& plan = PlanResolvent(g.psi);
  FTC_LANES r[l] = sv[l] - d * vh[l];
  ResolventLanes(plan, r, h * g.kappa_v * d * rho.rho1, h * g.kappa_v * d * g.zeta_v, w, b.lanes);
  FTC_LANES vn[l] = vh[l] + (r[l] - w[l]) / d;
  FTC_LANES r[l] = (sx[l] + h * sv[l]) - d * xh[l] - h * d * vn[l];
  ResolventLanes(plan, r, h * g.kappa_x * d * rho.rho2, h * g.kappa_x * d * g.zeta_x, w, b.lanes);
  FTC_LANES xn[l] = xh[l] + h * vn[l] + (r[l] - w[l]) / d;
}

/// Controller C-ff (ControlImplicit of controller.cc) for follower i, after the observer.
[[gnu::always_inline]] inline void ControlImplicitLanes(const Problem& p, const FollowerConfig& c, std::size_t i,
                                                        Block& b, const GainSample& gs) {
  const ControllerGains& k = c.controller;
  const double h = p.h;
  const double rho3 = gs.rho3;
  const double rho3_dot = gs.rho3_dot;
  const double* x = &b.x[i * kBlock];
  const double* v = &b.v[i * kBlock];
  const double* xh = &b.xh[i * kBlock];
  const double* vh = &b.vh[i * kBlock];
  const double* xn = &b.xh_next[i * kBlock];
  const double* vn = &b.vh_next[i * kBlock];
  double* u = &b.u[i * kBlock];
  double px[kBlock], pv[kBlock], ex[kBlock], ev[kBlock], e0[kBlock], z[kBlock], bb[kBlock], b0[kBlock], ustar[kBlock],
      nustar[kBlock];
  const double a = rho3 * rho3;
  const double kap = 0.5 * h * rho3;
  const double root_c1_half = std::sqrt(0.5 * k.c1);
  const double alpha1 = k.alpha1;
  const double beta1 = k.beta1;
  const double d = c.offset;  // formation offset: x_i - d_i for x_i (FollowerControl)
  FTC_LANES {
    ex[l] = (x[l] - d) - xh[l];
    ev[l] = v[l] - vh[l];
    px[l] = (x[l] - d) + h * v[l] - xn[l];
    pv[l] = v[l] - vn[l];
    bb[l] = (rho3_dot / rho3) * ev[l];
    b0[l] = 0.5 * k.c1 * implicit::PhiPrime(k, ex[l]) + k.zeta;
    e0[l] = px[l] - 0.5 * h * pv[l];
  }
  // 1. The control that puts the end state on sigma = 0.
  ResolventLanes(PlanResolvent(k.surface), e0, kap * root_c1_half, 0.0, z, b.lanes);
  FTC_LANES {
    const double az = std::fabs(z[l]);
    const double y = -Sign(z[l]) * root_c1_half * std::sqrt(alpha1 * az + beta1 * az * az * az);
    ustar[l] = (rho3 * y - pv[l]) / h;
    nustar[l] = (ustar[l] - bb[l]) / a;
    u[l] = ustar[l];  // 2. on the surface: the nominal equivalent control
  }
  // 3. Off the surface: J(t) = t - B0 - G2 Psi2(|s+(a sg t + b)|) = 0 on (B0, |nu*|).
  const Psi& psi2 = k.psi2;
  const Exponent pm1(psi2.p().value() - 1.0);
  const Exponent qm1(psi2.q().value() - 1.0);
  const double alpha2 = psi2.alpha(), beta2 = psi2.beta(), k2 = psi2.k().value();
  const double alpha_p = alpha2 * psi2.p().value(), beta_q = beta2 * psi2.q().value();
  // Rarely entered (off the surface, a lane at a time): narrow groups.
  constexpr int G = kNarrow;
  for (int g0 = 0; g0 < b.lanes; g0 += G) {
    std::int64_t active[kBlock];  // 0 or 1: the width of a double, so that the loops vectorise
    double t[kBlock], lo[kBlock], hi[kBlock], sg[kBlock], prev[kBlock], sig0[kBlock], p2[kBlock], tmp[kBlock];
    std::int64_t live = 0;
    FTC_GROUP {
      active[l] = static_cast<std::int64_t>(!(std::fabs(nustar[l]) <= b0[l]));
      live += active[l];
    }
    if (live == 0) continue;
    FTC_GROUP {
      sg[l] = Sign(nustar[l]);
      lo[l] = b0[l];
      hi[l] = std::fabs(nustar[l]);
      prev[l] = std::numeric_limits<double>::infinity();
      sig0[l] = std::fabs(SlidingVariable(k, ex[l], ev[l] / rho3));
    }
    PsiGroup<G>(psi2, sig0, p2, tmp, g0);
    FTC_GROUP {
      const double t0 = b0[l] + k.g2 * p2[l];
      t[l] = !((t0 > lo[l]) & (t0 < hi[l])) ? 0.5 * (lo[l] + hi[l]) : t0;
    }
    for (int it = 0; it < 200 && live > 0; ++it) {
      double sp[kBlock], dsdu[kBlock], ps[kBlock], pp[kBlock], qq[kBlock], pm[kBlock], qm[kBlock];
      FTC_GROUP sp[l] = std::fabs(implicit::SPlus(k, px[l], pv[l], rho3, h, a * sg[l] * t[l] + bb[l], dsdu[l]));
      PsiGroup<G>(psi2, sp, ps, tmp, g0);
      PowGroup<G>(psi2.p(), sp, pp, g0);
      PowGroup<G>(psi2.q(), sp, qq, g0);
      PowGroup<G>(pm1, sp, pm, g0);
      PowGroup<G>(qm1, sp, qm, g0);
      live = 0;
      FTC_GROUP {
        const double j = t[l] - b0[l] - k.g2 * ps[l];
        const double pprime =
            implicit::PsiPrimeOf(k2, ps[l], alpha2 * pp[l] + beta2 * qq[l], alpha_p * pm[l] + beta_q * qm[l]);
        const double dj = 1.0 + k.g2 * pprime * a * dsdu[l];
        const bool go = implicit::CffStep(active[l] != 0, j, dj, t[l], lo[l], hi[l], prev[l]);
        active[l] = static_cast<std::int64_t>(go);
        live += active[l];
      }
    }
    FTC_GROUP u[l] = !(std::fabs(nustar[l]) <= b0[l]) ? a * sg[l] * t[l] + bb[l] : u[l];
  }
}

}  // namespace

#if defined(__x86_64__) && !defined(FTC_NO_TARGET_CLONES)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void StepImplicitLanes(const Problem& p, const FollowerConfig& c, std::size_t i, Block& b, double t,
                       const GainSample& rho) {
  ObserveImplicitLanes(p, c, i, b, rho);
  if (t < c.controller_start) {
    double* u = &b.u[i * kBlock];
    FTC_LANES u[l] = 0.0;
    return;
  }
  ControlImplicitLanes(p, c, i, b, rho);
}

}  // namespace ftc::batch
