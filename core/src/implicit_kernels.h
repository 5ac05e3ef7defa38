#pragma once
// Private to core/: the formulas of the implicit scheme (docs/sampled-data.md) that both the
// scalar laws (observer.cc: Resolvent; controller.cc: ControlImplicit) and the batched engine's
// lane loops (batch_implicit.cc) evaluate. Written once, branch-free (selects only), and
// always inlined: the scalar loops call them on one value, the lane loops inline them into a
// loop over 8 lanes, where they vectorise. Both round identically because they are the same
// operations in the same order; core/tests/batch_test.cc checks every lane bit for bit.

#include <cmath>
#include <limits>

#include "ftc/controller.h"
#include "ftc/power.h"

namespace ftc::implicit {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// std::isfinite as a comparison, which vectorises: false for NaN and for +-inf.
[[gnu::always_inline]] inline bool Finite(double a) {
  return std::fabs(a) <= std::numeric_limits<double>::max();
}

// --- The resolvent (docs/sampled-data.md, "Resolvent"; ResolventPlan in power.h) ---
//
// With a = |w|, R = |r| - c_zeta > 0 and a = t^A: G(t) = t^A + c_psi t^m (alpha + beta t^M)^k - R,
// increasing on t >= 0 with G(0) = -R.

/// The initial bracket's s0 = t0^m: each term of g alone reaches R at its own bound, so g(s0) >= 0
/// (doc 2.2). r_kp = R^(kp); lin = R / (c_psi alpha^k); cap = (R / (c_psi beta^k))^(1/(1 + nk)),
/// from above. With c_psi = 0 only the first term is present (lin and cap are then unused).
[[gnu::always_inline]] inline double ResolventS0(double r_kp, double c_psi, double lin, double cap) {
  return c_psi > 0.0 ? MinOf(MinOf(r_kp, lin), cap) : r_kp;
}

/// G(t) and G'(t) from one evaluation of the powers ta = t^A, tm = t^m, tbm = t^M and
/// kin = inner^k, inner = alpha + beta t^M.
[[gnu::always_inline]] inline double ResolventG(const ResolventPlan& p, double c_psi, double big_r, double t, double ta,
                                                double tm, double tbm, double inner, double kin, double& dg) {
  const double inv_t = t > 0.0 ? 1.0 / t : 0.0;
  dg = p.big_a * ta * inv_t +
       c_psi * (p.m * tm * inv_t * kin + tm * p.k * kin / inner * (p.beta * p.big_m * tbm * inv_t));
  return ta + c_psi * tm * kin - big_r;
}

/// One bracketed, bisection-safeguarded Newton step on G from t in [lo, hi], G(t) = gv, G'(t) = dg;
/// tol = 1e-14 R. A lane that is not active, or whose |G| is within tol, keeps its t. Returns
/// whether the iteration goes on.
[[gnu::always_inline]] inline bool ResolventStep(bool active, double gv, double dg, double tol, double& t, double& lo,
                                                 double& hi) {
  const bool step = active & !(std::fabs(gv) <= tol);
  const double h2 = (step & (gv > 0.0)) ? t : hi;
  const double l2 = (step & !(gv > 0.0)) ? t : lo;
  double next = ((dg > 0.0) & Finite(dg)) ? t - gv / dg : 0.5 * (l2 + h2);
  next = !((next > l2) & (next < h2)) ? 0.5 * (l2 + h2) : next;  // safeguard: bisect
  const bool stop = (next == t) | (h2 - l2 <= kEps * h2);
  hi = h2;
  lo = l2;
  t = step ? next : t;
  return step & !stop;
}

// --- Controller C-ff (docs/sampled-data.md, "Controller C-ff"; paper eqs. (34)-(35)) ---

/// phi(e_x) = alpha1 e_x + beta1 e_x^3 and its derivative.
[[gnu::always_inline]] inline double Phi(const ControllerGains& c, double ex) {
  return c.alpha1 * ex + c.beta1 * ex * ex * ex;
}
[[gnu::always_inline]] inline double PhiPrime(const ControllerGains& c, double ex) {
  return c.alpha1 + 3.0 * c.beta1 * ex * ex;
}

/// s+(u): the sliding variable of the end state under the constant input u, and ds+/du
/// (one-sided where S = 0, through S >= DBL_MIN).
[[gnu::always_inline]] inline double SPlus(const ControllerGains& c, double px, double pv, double rho3, double h,
                                           double u, double& dsdu) {
  const double ex_plus = px + 0.5 * h * h * u;
  const double et = (pv + h * u) / rho3;
  const double yy = et * std::fabs(et) + c.c1 * Phi(c, ex_plus);
  const double big_s = std::sqrt(std::fabs(yy));
  constexpr double kTiny = std::numeric_limits<double>::min();
  const double s_safe = !(big_s >= kTiny) ? kTiny : big_s;  // std::fmax(big_s, DBL_MIN), NaN included
  dsdu = (h / rho3) * (1.0 + std::fabs(et) / s_safe) + 0.5 * h * h * c.c1 * PhiPrime(c, ex_plus) / (2.0 * s_safe);
  return et + Sign(yy) * big_s;
}

/// Psi'(a) = k Psi(a) / inner (alpha p a^(p-1) + beta q a^(q-1)), inner = alpha a^p + beta a^q,
/// from ps = Psi(a), inner, and sum = alpha p a^(p-1) + beta q a^(q-1); 0 where inner <= 0.
[[gnu::always_inline]] inline double PsiPrimeOf(double k, double ps, double inner, double sum) {
  const double ratio = k * ps / inner;
  return inner <= 0.0 ? 0.0 : ratio * sum;
}

/// One safeguarded Newton step on J(t) = t - B0 - G2 Psi2(|s+(a sg t + b)|) from t in [lo, hi],
/// J(t) = j, J'(t) = dj; prev is the previous |J|. Bisects when Newton leaves the bracket, does
/// not halve |J|, or is not finite. Returns whether the iteration goes on.
[[gnu::always_inline]] inline bool CffStep(bool active, double j, double dj, double& t, double& lo, double& hi,
                                           double& prev) {
  const bool step = active & !(std::fabs(j) <= 1e-12 * (1.0 + t));
  const double l2 = (step & (j < 0.0)) ? t : lo;
  const double h2 = (step & !(j < 0.0)) ? t : hi;
  double next = t - j / dj;
  const bool bisect = !((next > l2) & (next < h2)) | (std::fabs(j) > 0.5 * prev) | !Finite(next);
  next = bisect ? 0.5 * (l2 + h2) : next;
  const bool stop = (next == t) | (h2 - l2 <= 4.0 * kEps * h2);
  prev = step ? std::fabs(j) : prev;
  lo = l2;
  hi = h2;
  t = step ? next : t;
  return step & !stop;
}

}  // namespace ftc::implicit
