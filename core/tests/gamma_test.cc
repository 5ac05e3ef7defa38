#include "ftc/gamma.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ftc {
namespace {

// Independent reference: the settling time of x' = -Psi(|x|) sign(x) from x0 is
// T(x0) = int_0^x0 dx / Psi(x), which increases to gamma(rho) as x0 -> infinity (the bound of
// Theorem 1 is the supremum). Integrate in u = ln x with the trapezoid rule.
double SettlingIntegral(const PqkParams& r, double lo_exp, double hi_exp) {
  const Psi psi(r);
  const int n = 400000;
  const double du = (hi_exp - lo_exp) / n;
  double sum = 0.0;
  for (int m = 0; m <= n; ++m) {
    const double x = std::exp(lo_exp + m * du);
    const double f = x / psi(x);
    sum += (m == 0 || m == n) ? 0.5 * f : f;
  }
  return sum * du;
}

TEST(GammaRho, PaperObserverValue) {
  // docs/paper-notes.md: gamma(rho) = 4.99681 for alpha = 1, beta = 2, p = 1.5, q = 3, k = 0.5.
  EXPECT_NEAR(GammaRho({1.0, 2.0, 1.5, 3.0, 0.5}), 4.99681, 5e-6);
}

TEST(GammaRho, EqualsTheSettlingTimeFromInfinity) {
  for (const PqkParams r :
       {PqkParams{1.0, 2.0, 1.5, 3.0, 0.5}, PqkParams{0.5, 3.0, 0.5, 2.0, 1.0}, PqkParams{2.0, 0.7, 0.8, 4.0, 0.6}}) {
    // The integrand decays like x^(1-kq) and grows like x^(1-kp) near 0: e^-60..e^60 leaves
    // tails below 1e-6 of the total for these exponents. Trapezoid error is ~1e-8.
    EXPECT_NEAR(SettlingIntegral(r, -60.0, 60.0), GammaRho(r), 2e-5 * GammaRho(r)) << r.p << " " << r.q << " " << r.k;
  }
}

TEST(GammaRho, InvalidParametersGiveNaN) {
  EXPECT_TRUE(std::isnan(GammaRho({1.0, 2.0, 3.0, 1.5, 0.5})));  // kp > 1
  EXPECT_TRUE(std::isnan(GammaRho({1.0, 2.0, 1.5, 1.8, 0.5})));  // kq < 1
  EXPECT_TRUE(std::isnan(GammaRho({0.0, 2.0, 1.5, 3.0, 0.5})));  // alpha = 0
}

TEST(Gamma1Gamma2, PaperControllerValues) {
  // docs/sampled-data.md: c1 = gamma1^2 / That_c1^2 = 13.750372, G2 = gamma2 / That_c2 = 7.066555
  // for alpha1 = alpha2 = 1/4, beta1 = beta2 = 4, That = 1 s.
  const double g1 = Gamma1(0.25, 4.0);
  EXPECT_NEAR(g1 * g1, 13.750372, 5e-6);
  EXPECT_NEAR(Gamma2({0.25, 4.0, 1.5, 3.0, 0.5}), 7.066555, 5e-6);
  // gamma1 is gamma(rho) with p = 1, q = 3, k = 1/2 (the surface's reduced dynamics).
  EXPECT_NEAR(g1, GammaRho({0.25, 4.0, 1.0, 3.0, 0.5}), 1e-12);
}

TEST(Exponent, FastPathsMatchPow) {
  for (double e : {0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 0.75, 2.5}) {
    const Exponent ex(e);
    for (double a : {0.0, 1e-9, 0.3, 1.0, 7.5, 1e6}) {
      EXPECT_NEAR(ex.Apply(a), std::pow(a, e), 1e-14 * (1.0 + std::pow(a, e))) << e << " " << a;
    }
  }
}

}  // namespace
}  // namespace ftc
