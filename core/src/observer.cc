#include "ftc/observer.h"

#include <cmath>
#include <initializer_list>
#include <limits>

#include "implicit_kernels.h"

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
  return Resolvent(PlanResolvent(psi), r, c_psi, c_zeta);
}

double Resolvent(const ResolventPlan& p, double r, double c_psi, double c_zeta) {
  const double abs_r = std::fabs(r);
  if (abs_r <= c_zeta) return 0.0;  // set-valued branch: 0 in r - c_psi Psi(0) Sgn(0)
  const double big_r = abs_r - c_zeta;
  // The bracket [0, t0] with G(t0) >= 0 (implicit_kernels.h), t0 = s0^(1/m) widened by a few
  // ulps against the rounding of the root (an upper bound is all it needs).
  const double s0 = implicit::ResolventS0(p.kp_exp.Apply(big_r), c_psi, big_r / (c_psi * p.k_exp.Apply(p.alpha)),
                                          UpperPow(p.cap_exp, big_r / (c_psi * p.k_exp.Apply(p.beta))));
  const double t0 = p.m == 3.0 ? CbrtUpper(s0) : p.s_to_t.Apply(s0) * (1.0 + 4.0 * implicit::kEps);
  double lo = 0.0;
  double hi = t0;
  double t = t0;
  const double tol = 1e-14 * big_r;
  for (int it = 0; it < 200; ++it) {
    const double tbm = p.t_big_m.Apply(t);
    const double inner = p.alpha + p.beta * tbm;
    double dg = 0.0;
    const double gv =
        implicit::ResolventG(p, c_psi, big_r, t, p.t_a.Apply(t), p.t_m.Apply(t), tbm, inner, p.k_exp.Apply(inner), dg);
    if (!implicit::ResolventStep(true, gv, dg, tol, t, lo, hi)) break;
  }
  return Sign(r) * p.t_a.Apply(t);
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
