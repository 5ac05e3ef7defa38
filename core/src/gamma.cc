#include "ftc/gamma.h"

#include <cmath>
#include <limits>

namespace ftc {

double GammaRho(const PqkParams& r) {
  const bool valid =
      r.alpha > 0 && r.beta > 0 && r.p > 0 && r.q > 0 && r.k > 0 && r.q != r.p && r.k * r.p < 1.0 && r.k * r.q > 1.0;
  if (!valid) return std::numeric_limits<double>::quiet_NaN();
  const double mp = (1.0 - r.k * r.p) / (r.q - r.p);
  const double mq = (r.k * r.q - 1.0) / (r.q - r.p);
  return std::tgamma(mp) * std::tgamma(mq) / (std::pow(r.alpha, r.k) * std::tgamma(r.k) * (r.q - r.p)) *
         std::pow(r.alpha / r.beta, mp);
}

double Gamma1(double alpha1, double beta1) {
  if (!(alpha1 > 0 && beta1 > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double g14 = std::tgamma(0.25);
  return g14 * g14 / (2.0 * std::sqrt(alpha1) * std::tgamma(0.5)) * std::pow(alpha1 / beta1, 0.25);
}

double Gamma2(const PqkParams& r) {
  return GammaRho(r);
}

}  // namespace ftc
