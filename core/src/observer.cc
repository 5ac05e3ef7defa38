#include "ftc/observer.h"

#include <cmath>
#include <limits>

namespace ftc {

LocalSums ComputeLocalSums(const NeighbourEstimate* neighbours, std::size_t count, double b, double x0, double v0) {
  LocalSums s;
  for (std::size_t n = 0; n < count; ++n) {
    s.d += neighbours[n].weight;
    s.sx += neighbours[n].weight * neighbours[n].xhat;
    s.sv += neighbours[n].weight * neighbours[n].vhat;
  }
  if (b > 0.0) {
    s.d += b;
    s.sx += b * x0;
    s.sv += b * v0;
  }
  return s;
}

LeaderEstimate ObserverRate(const ObserverGains& g, const LocalSums& s, const LeaderEstimate& own, double rho1,
                            double rho2) {
  const double e1 = s.sx - s.d * own.xhat;
  const double e2 = s.sv - s.d * own.vhat;
  LeaderEstimate rate;
  rate.xhat = own.vhat + g.kappa_x * (rho2 * g.psi(std::fabs(e1)) + g.zeta_x) * Sign(e1);
  rate.vhat = g.kappa_v * (rho1 * g.psi(std::fabs(e2)) + g.zeta_v) * Sign(e2);
  return rate;
}

LeaderEstimate ObserverStepEuler(const ObserverGains& g, const LocalSums& s, const LeaderEstimate& own, double rho1,
                                 double rho2, double h) {
  const LeaderEstimate rate = ObserverRate(g, s, own, rho1, rho2);
  return {own.xhat + h * rate.xhat, own.vhat + h * rate.vhat};
}

double Resolvent(const Psi& psi, double r, double c_psi, double c_zeta) {
  const double abs_r = std::fabs(r);
  if (abs_r <= c_zeta) return 0.0;  // set-valued branch: 0 in r - c_psi Psi(0) Sgn(0)
  const double big_r = abs_r - c_zeta;
  const PqkParams pr = psi.params();
  const double kp = pr.k * pr.p;
  const Exponent inv_kp(1.0 / kp);           // a = s^(1/(kp))
  const Exponent n_exp((pr.q - pr.p) / kp);  // n
  const Exponent k_exp(pr.k);
  // g(s) = s^(1/(kp)) + c_psi s (alpha + beta s^n)^k - R, increasing, g(0) = -R; g and g'
  // from one evaluation of the powers (a = s^(1/(kp)) costs a cube root for the paper's kp = 3/4).
  const double n = n_exp.value();
  auto g_and_dg = [&](double s, double* dg) {
    const double a = inv_kp.Apply(s);
    const double ns = n_exp.Apply(s);
    const double inner = pr.alpha + pr.beta * ns;
    const double kin = k_exp.Apply(inner);
    const double d_inner = pr.beta * n * (s > 0.0 ? ns / s : 0.0);
    const double da = (1.0 / kp) * (s > 0.0 ? a / s : 0.0);
    *dg = da + c_psi * (kin + s * pr.k * kin / inner * d_inner);
    return a + c_psi * s * kin - big_r;
  };
  // Each term of g alone reaches R at its own bound, so g(s0) >= 0 (doc 2.2).
  double s0 = Exponent(kp).Apply(big_r);
  if (c_psi > 0.0) {
    s0 = std::fmin(s0, big_r / (c_psi * k_exp.Apply(pr.alpha)));
    s0 = std::fmin(s0, Exponent(1.0 / (1.0 + n_exp.value() * pr.k)).Apply(big_r / (c_psi * k_exp.Apply(pr.beta))));
  }
  double lo = 0.0;
  double hi = s0;
  double s = s0;
  const double tol = 1e-14 * big_r;
  for (int it = 0; it < 200; ++it) {
    double dg = 0.0;
    const double gv = g_and_dg(s, &dg);
    if (std::fabs(gv) <= tol) break;
    if (gv > 0.0)
      hi = s;
    else
      lo = s;
    double next = (dg > 0.0 && std::isfinite(dg)) ? s - gv / dg : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // safeguard: bisect
    if (next == s || hi - lo <= std::numeric_limits<double>::epsilon() * hi) {
      s = next;
      break;
    }
    s = next;
  }
  return Sign(r) * inv_kp.Apply(s);
}

LeaderEstimate ObserverStepImplicit(const ObserverGains& g, const LocalSums& s, const LeaderEstimate& own, double rho1,
                                    double rho2, double h) {
  const double d = s.d;
  if (!(d > 0.0)) return {own.xhat + h * own.vhat, own.vhat};  // no input at all: e = 0, pure prediction
  const double r_v = s.sv - d * own.vhat;
  const double w_v = Resolvent(g.psi, r_v, h * g.kappa_v * d * rho1, h * g.kappa_v * d * g.zeta_v);
  LeaderEstimate next;
  next.vhat = own.vhat + (r_v - w_v) / d;
  const double r_x = (s.sx + h * s.sv) - d * own.xhat - h * d * next.vhat;
  const double w_x = Resolvent(g.psi, r_x, h * g.kappa_x * d * rho2, h * g.kappa_x * d * g.zeta_x);
  next.xhat = own.xhat + h * next.vhat + (r_x - w_x) / d;
  return next;
}

}  // namespace ftc
