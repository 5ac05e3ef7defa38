// The implicit scheme of the batched engine (batch.h): observer B* and controller C-ff
// (docs/sampled-data.md) over a block of lanes. Each Newton iteration of the scalar code
// (Resolvent in observer.cc, ControlImplicit in controller.cc) becomes one pass over a group
// of kGroup lanes (only the groups that hold real lanes: a short block is not padded here): a lane whose iteration has
// stopped keeps its value (a select), the others take the same step the scalar loop takes, so every lane ends with the
// scalar result's bits. Compiled like batch.cc: -O3 -fno-math-errno -ffp-contract=off.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "batch_lanes.h"
#include "ftc/controller.h"
#include "ftc/resolvent.h"

namespace ftc::batch {

namespace {

constexpr int kGroup = 8;  ///< lanes whose Newton iterations run together (one AVX-512 vector)
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kTiny = std::numeric_limits<double>::min();

#define FTC_GROUP _Pragma("GCC ivdep") for (int l = g0; l < g0 + kGroup; ++l)

[[gnu::always_inline]] inline bool Finite(double a) {
  return std::fabs(a) <= std::numeric_limits<double>::max();
}

[[gnu::always_inline]] inline void PowGroup(const Exponent& e, const double* a, double* out, int g0) {
  PowRange<kGroup>(e, a, out, g0);
}
[[gnu::always_inline]] inline void PsiGroup(const Psi& psi, const double* a, double* out, double* tmp, int g0) {
  PsiRange<kGroup>(psi, a, out, tmp, g0);
}

/// w = Resolvent(plan, r, c_psi, c_zeta) for every lane (observer.cc), c_psi and c_zeta
/// shared by the lanes.
[[gnu::always_inline]] inline void ResolventLanes(const ResolventPlan& p, const double* r, double c_psi, double c_zeta,
                                                  double* w, int lanes) {
  for (int g0 = 0; g0 < lanes; g0 += kGroup) {
    double t[kBlock], lo[kBlock], hi[kBlock], big_r[kBlock], tol[kBlock];
    std::int64_t active[kBlock];  // 0 or 1: the width of a double, so that the loops vectorise
    std::int64_t live = 0;
    for (int l = g0; l < g0 + kGroup; ++l) {
      const double abs_r = std::fabs(r[l]);
      active[l] = !(abs_r <= c_zeta) ? 1 : 0;
      big_r[l] = abs_r - c_zeta;
      if (!active[l]) {
        t[l] = lo[l] = hi[l] = tol[l] = 0.0;
        continue;
      }
      ++live;
      double s0 = p.kp_exp.Apply(big_r[l]);
      if (c_psi > 0.0) {
        s0 = std::fmin(s0, big_r[l] / (c_psi * p.k_exp.Apply(p.alpha)));
        s0 = std::fmin(s0, UpperPow(p.cap_exp, big_r[l] / (c_psi * p.k_exp.Apply(p.beta))));
      }
      const double t0 = p.m == 3.0 ? CbrtUpper(s0) : p.s_to_t.Apply(s0) * (1.0 + 4.0 * kEps);
      lo[l] = 0.0;
      hi[l] = t0;
      t[l] = t0;
      tol[l] = 1e-14 * big_r[l];
    }
    for (int it = 0; it < 200 && live > 0; ++it) {
      double ta[kBlock], tm[kBlock], tbm[kBlock], inner_a[kBlock], kin_a[kBlock];
      PowGroup(p.t_a, t, ta, g0);
      PowGroup(p.t_m, t, tm, g0);
      PowGroup(p.t_big_m, t, tbm, g0);
      FTC_GROUP inner_a[l] = p.alpha + p.beta * tbm[l];
      PowGroup(p.k_exp, inner_a, kin_a, g0);
      live = 0;
      FTC_GROUP {
        const double inner = inner_a[l];
        const double kin = kin_a[l];
        const double inv_t = t[l] > 0.0 ? 1.0 / t[l] : 0.0;
        const double dg =
            p.big_a * ta[l] * inv_t +
            c_psi * (p.m * tm[l] * inv_t * kin + tm[l] * p.k * kin / inner * (p.beta * p.big_m * tbm[l] * inv_t));
        const double gv = ta[l] + c_psi * tm[l] * kin - big_r[l];
        const bool step = (active[l] != 0) & !(std::fabs(gv) <= tol[l]);
        const double h2 = (step & (gv > 0.0)) ? t[l] : hi[l];
        const double l2 = (step & !(gv > 0.0)) ? t[l] : lo[l];
        double next = ((dg > 0.0) & Finite(dg)) ? t[l] - gv / dg : 0.5 * (l2 + h2);
        next = !((next > l2) & (next < h2)) ? 0.5 * (l2 + h2) : next;
        const bool stop = (next == t[l]) | (h2 - l2 <= kEps * h2);
        hi[l] = h2;
        lo[l] = l2;
        t[l] = step ? next : t[l];
        active[l] = static_cast<std::int64_t>(step & !stop);
        live += active[l];
      }
    }
    double ta[kBlock];
    PowGroup(p.t_a, t, ta, g0);
    FTC_GROUP w[l] = !(std::fabs(r[l]) <= c_zeta) ? SignOf(r[l]) * ta[l] : 0.0;
  }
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

[[gnu::always_inline]] inline double PhiOf(const ControllerGains& c, double ex) {
  return c.alpha1 * ex + c.beta1 * ex * ex * ex;
}
[[gnu::always_inline]] inline double PhiPrimeOf(const ControllerGains& c, double ex) {
  return c.alpha1 + 3.0 * c.beta1 * ex * ex;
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
  FTC_LANES {
    ex[l] = x[l] - xh[l];
    ev[l] = v[l] - vh[l];
    px[l] = x[l] + h * v[l] - xn[l];
    pv[l] = v[l] - vn[l];
    bb[l] = (rho3_dot / rho3) * ev[l];
    b0[l] = 0.5 * k.c1 * PhiPrimeOf(k, ex[l]) + k.zeta;
    e0[l] = px[l] - 0.5 * h * pv[l];
  }
  // 1. The control that puts the end state on sigma = 0.
  ResolventLanes(PlanResolvent(k.surface), e0, kap * root_c1_half, 0.0, z, b.lanes);
  FTC_LANES {
    const double az = std::fabs(z[l]);
    const double y = -SignOf(z[l]) * root_c1_half * std::sqrt(k.alpha1 * az + k.beta1 * az * az * az);
    ustar[l] = (rho3 * y - pv[l]) / h;
    nustar[l] = (ustar[l] - bb[l]) / a;
    u[l] = ustar[l];  // 2. on the surface: the nominal equivalent control
  }
  // 3. Off the surface: J(t) = t - B0 - G2 Psi2(|s+(a sg t + b)|) = 0 on (B0, |nu*|).
  for (int g0 = 0; g0 < b.lanes; g0 += kGroup) {
    std::int64_t active[kBlock];  // 0 or 1: the width of a double, so that the loops vectorise
    double t[kBlock], lo[kBlock], hi[kBlock], sg[kBlock], prev[kBlock], sig0[kBlock], p2[kBlock], tmp[kBlock];
    std::int64_t live = 0;
    FTC_GROUP {
      active[l] = !(std::fabs(nustar[l]) <= b0[l]) ? 1 : 0;
      live += active[l];
      sg[l] = SignOf(nustar[l]);
      lo[l] = b0[l];
      hi[l] = std::fabs(nustar[l]);
      prev[l] = std::numeric_limits<double>::infinity();
      // |SlidingVariable(e_x, e_v / rho3)|
      const double es = ev[l] / rho3;
      const double y = es * std::fabs(es) + k.c1 * PhiOf(k, ex[l]);
      sig0[l] = std::fabs(es + SignOf(y) * std::sqrt(std::fabs(y)));
    }
    if (live == 0) continue;
    PsiGroup(k.psi2, sig0, p2, tmp, g0);
    FTC_GROUP {
      const double t0 = b0[l] + k.g2 * p2[l];
      t[l] = !(t0 > lo[l] && t0 < hi[l]) ? 0.5 * (lo[l] + hi[l]) : t0;
    }
    const Psi& psi2 = k.psi2;
    const Exponent pm1(psi2.p().value() - 1.0);
    const Exponent qm1(psi2.q().value() - 1.0);
    const double alpha2 = psi2.alpha(), beta2 = psi2.beta(), k2 = psi2.k().value();
    const double alpha_p = alpha2 * psi2.p().value(), beta_q = beta2 * psi2.q().value();
    for (int it = 0; it < 200 && live > 0; ++it) {
      double sp[kBlock], dsdu[kBlock], asp[kBlock], ps[kBlock], pp[kBlock], qq[kBlock], pm[kBlock], qm[kBlock];
      FTC_GROUP {
        const double uu = a * sg[l] * t[l] + bb[l];
        const double exp_ = px[l] + 0.5 * h * h * uu;
        const double et = (pv[l] + h * uu) / rho3;
        const double yy = et * std::fabs(et) + k.c1 * PhiOf(k, exp_);
        const double big_s = std::sqrt(std::fabs(yy));
        // std::fmax(big_s, DBL_MIN) as a select (the same value, NaN included), which vectorises
        const double s_safe = !(big_s >= kTiny) ? kTiny : big_s;
        dsdu[l] =
            (h / rho3) * (1.0 + std::fabs(et) / s_safe) + 0.5 * h * h * k.c1 * PhiPrimeOf(k, exp_) / (2.0 * s_safe);
        sp[l] = et + SignOf(yy) * big_s;
        asp[l] = std::fabs(sp[l]);
      }
      PsiGroup(psi2, asp, ps, tmp, g0);
      // PsiPrime of controller.cc: k Psi(a) / inner (alpha p a^(p-1) + beta q a^(q-1))
      PowGroup(psi2.p(), asp, pp, g0);
      PowGroup(psi2.q(), asp, qq, g0);
      PowGroup(pm1, asp, pm, g0);
      PowGroup(qm1, asp, qm, g0);
      live = 0;
      FTC_GROUP {
        const double j = t[l] - b0[l] - k.g2 * ps[l];
        const bool step = (active[l] != 0) & !(std::fabs(j) <= 1e-12 * (1.0 + t[l]));
        const double l2 = (step & (j < 0.0)) ? t[l] : lo[l];
        const double h2 = (step & !(j < 0.0)) ? t[l] : hi[l];
        const double inner = alpha2 * pp[l] + beta2 * qq[l];
        const double ratio = k2 * ps[l] / inner;
        const double sum = alpha_p * pm[l] + beta_q * qm[l];
        const double pprime = inner <= 0.0 ? 0.0 : ratio * sum;
        const double dj = 1.0 + k.g2 * pprime * a * dsdu[l];
        double next = t[l] - j / dj;
        const bool bisect = !((next > l2) & (next < h2)) | (std::fabs(j) > 0.5 * prev[l]) | !Finite(next);
        next = bisect ? 0.5 * (l2 + h2) : next;
        const bool stop = (next == t[l]) | (h2 - l2 <= 4.0 * kEps * h2);
        prev[l] = step ? std::fabs(j) : prev[l];
        lo[l] = l2;
        hi[l] = h2;
        t[l] = step ? next : t[l];
        active[l] = static_cast<std::int64_t>(step & !stop);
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
