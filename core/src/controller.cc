#include "ftc/controller.h"

#include <cmath>
#include <limits>

#include "ftc/gamma.h"
#include "ftc/resolvent.h"
#include "implicit_kernels.h"

namespace ftc {

using implicit::Phi;
using implicit::PhiPrime;

namespace {
/// Psi'(a) (implicit_kernels.h, PsiPrimeOf).
double PsiPrime(const Psi& psi, double a) {
  const double p = psi.p().value();
  const double q = psi.q().value();
  const double inner = psi.alpha() * psi.p().Apply(a) + psi.beta() * psi.q().Apply(a);
  const double sum = psi.alpha() * p * Exponent(p - 1.0).Apply(a) + psi.beta() * q * Exponent(q - 1.0).Apply(a);
  return implicit::PsiPrimeOf(psi.k().value(), psi(a), inner, sum);
}
}  // namespace

ControllerGains MakeControllerGains(double alpha1, double beta1, const PqkParams& rho2, double that_c1, double that_c2,
                                    double zeta) {
  ControllerGains c;
  c.alpha1 = alpha1;
  c.beta1 = beta1;
  c.psi2 = Psi(rho2);
  const double g1 = Gamma1(alpha1, beta1);
  c.c1 = g1 * g1 / (that_c1 * that_c1);
  c.g2 = Gamma2(rho2) / that_c2;
  c.zeta = zeta;
  c.surface = Psi(PqkParams{alpha1, beta1, 1.0, 3.0, 0.5});
  return c;
}

double SlidingVariable(const ControllerGains& c, double ex, double ev) {
  const double y = ev * std::fabs(ev) + c.c1 * Phi(c, ex);
  return ev + Sign(y) * std::sqrt(std::fabs(y));
}

double Upsilon(const ControllerGains& c, double ex, double ev) {
  const double sigma = SlidingVariable(c, ex, ev);
  return -(c.g2 * c.psi2(std::fabs(sigma)) + 0.5 * c.c1 * PhiPrime(c, ex) + c.zeta) * Sign(sigma);
}

double ControlLaw(const ControllerGains& c, double ex, double ev, double rho3, double rho3_dot) {
  if (rho3 == 1.0 && rho3_dot == 0.0) return Upsilon(c, ex, ev);
  return rho3 * rho3 * Upsilon(c, ex, ev / rho3) + (rho3_dot / rho3) * ev;
}

double ControlImplicit(const ControllerGains& c, double px, double pv, double ex, double ev, double rho3,
                       double rho3_dot, double h) {
  const double a = rho3 * rho3;
  const double b = (rho3_dot / rho3) * ev;
  const double b0 = 0.5 * c.c1 * PhiPrime(c, ex) + c.zeta;
  // 1. Control that puts the end state on sigma = 0: z + kap sqrt(c1/2) [alpha1 z + beta1 z^3]^(1/2) = E0.
  const double e0 = px - 0.5 * h * pv;
  const double kap = 0.5 * h * rho3;
  const double root_c1_half = std::sqrt(0.5 * c.c1);
  const double z = Resolvent(c.surface, e0, kap * root_c1_half, 0.0);
  const double az = std::fabs(z);
  const double y = -Sign(z) * root_c1_half * std::sqrt(c.alpha1 * az + c.beta1 * az * az * az);
  const double u_star = (rho3 * y - pv) / h;
  const double nu_star = (u_star - b) / a;
  // 2. On the surface: the nominal equivalent control.
  if (std::fabs(nu_star) <= b0) return u_star;
  // 3. Off the surface: J(t) = t - B0 - G2 Psi2(|s+(a sg t + b)|) = 0 on (B0, |nu*|).
  const double sg = Sign(nu_star);
  double lo = b0;
  double hi = std::fabs(nu_star);
  double t = b0 + c.g2 * c.psi2(std::fabs(SlidingVariable(c, ex, ev / rho3)));
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  double prev_abs_j = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 200; ++it) {
    double dsdu = 0.0;
    const double sp = implicit::SPlus(c, px, pv, rho3, h, a * sg * t + b, dsdu);
    const double j = t - b0 - c.g2 * c.psi2(std::fabs(sp));
    const double dj = 1.0 + c.g2 * PsiPrime(c.psi2, std::fabs(sp)) * a * dsdu;
    if (!implicit::CffStep(true, j, dj, t, lo, hi, prev_abs_j)) break;
  }
  return a * sg * t + b;
}

}  // namespace ftc
