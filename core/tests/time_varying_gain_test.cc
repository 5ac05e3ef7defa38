#include "ftc/time_varying_gain.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace ftc {
namespace {

TEST(TimeVaryingGain, PaperEtas) {
  // eta_i = 1 - exp(-alpha_hat_i T_i) for the paper's (220, 0.016), (90, 0.055), (1.8, 1.5).
  EXPECT_NEAR((TimeVaryingGain{220.0, 0.016, 0.1, 0.0}.Eta()), 1.0 - std::exp(-3.52), 1e-15);
  EXPECT_NEAR((TimeVaryingGain{90.0, 0.055, 0.9, 0.0}.Eta()), 1.0 - std::exp(-4.95), 1e-15);
  // eta_3 T_c3 = 1.8656 s with T_c3 = 2 s (paper, Section 6.2)
  EXPECT_NEAR((TimeVaryingGain{1.8, 1.5, 2.0, 0.0}.WindowEnd()), 1.8656, 5e-5);
}

TEST(TimeVaryingGain, BoundedInsideItsWindowAndOneOutside) {
  const TimeVaryingGain g{90.0, 0.055, 0.9, 0.097};
  EXPECT_EQ(g.Value(0.0), 1.0);            // before t0
  EXPECT_EQ(g.Value(g.WindowEnd()), 1.0);  // window is half-open
  EXPECT_EQ(g.Value(5.0), 1.0);
  EXPECT_EQ(g.Derivative(5.0), 0.0);
  EXPECT_DOUBLE_EQ(g.Value(g.t0), g.MinValue());
  double prev = 0.0;
  const int n = 10000;
  for (int m = 0; m < n; ++m) {
    const double t = g.t0 + (g.WindowEnd() - g.t0) * m / n;
    const double v = g.Value(t);
    EXPECT_GE(v, g.MinValue() * (1 - 1e-12));
    EXPECT_LE(v, g.MaxValue() * (1 + 1e-12));
    EXPECT_GT(v, prev);  // increasing inside the window
    prev = v;
  }
  // The supremum is approached just before the window closes.
  EXPECT_NEAR(g.Value(g.WindowEnd() - 1e-12), g.MaxValue(), 1e-6 * g.MaxValue());
  EXPECT_TRUE(std::isfinite(g.MaxValue()));
}

// The tau-time a window covers, integral of kappa_hat dt over [t0, t0 + eta Tc): checked
// against a midpoint quadrature of Value() (independent of the closed form), and the paper's
// rho_1 (0.0129 s of tau against its deadline 0.1 s: Theorem 5's missing step).
TEST(TimeVaryingGain, TauCoveredIsTheIntegralOfTheGainOverItsWindow) {
  for (const TimeVaryingGain& g : {TimeVaryingGain{220.0, 0.016, 0.1, 0.0}, TimeVaryingGain{90.0, 0.055, 0.9, 0.097},
                                   TimeVaryingGain{1.8, 1.5, 2.0, 0.0}}) {
    const int n = 2000000;
    const double h = (g.WindowEnd() - g.t0) / n;
    double tau = 0.0;
    for (int m = 0; m < n; ++m) tau += g.Value(g.t0 + (m + 0.5) * h) * h;
    EXPECT_NEAR(g.TauCovered(), tau, 1e-6 * tau) << g.alpha_hat;
    EXPECT_LT(g.TauCovered(), g.T);
  }
  EXPECT_NEAR((TimeVaryingGain{220.0, 0.016, 0.1, 0.0}.TauCovered()), 0.012917, 1e-6);
}

TEST(TimeVaryingGain, SmallestCoveringHorizonCoversExactlyTheDeadline) {
  for (const auto& [a, tc] : {std::pair{220.0, 0.1}, std::pair{90.0, 0.9}, std::pair{1.8, 2.0}}) {
    const double t = SmallestCoveringHorizon(a, tc);
    EXPECT_NEAR((TimeVaryingGain{a, t, tc, 0.0}.TauCovered()), tc, 1e-12 * std::max(1.0, tc)) << a;
    EXPECT_LT((TimeVaryingGain{a, t * 0.999, tc, 0.0}.TauCovered()), tc) << a;
    EXPECT_TRUE(std::isfinite((TimeVaryingGain{a, t, tc, 0.0}.MaxValue()))) << a;
  }
  // Once alpha_hat Tc is large, T = Tc + ln 2 / alpha_hat: 0.1 + ln 2 / 220 for the paper's rho_1.
  EXPECT_NEAR(SmallestCoveringHorizon(220.0, 0.1), 0.1 + std::log(2.0) / 220.0, 1e-9);
}

TEST(TimeVaryingGain, DerivativeMatchesFiniteDifference) {
  const TimeVaryingGain g{1.8, 1.5, 2.0, 0.0};
  for (double t : {0.0, 0.3, 1.0, 1.7}) {
    const double eps = 1e-6;
    const double fd = (g.Value(t + eps) - g.Value(t - eps)) / (2 * eps);
    if (t == 0.0) continue;  // one-sided at t0
    EXPECT_NEAR(g.Derivative(t), fd, 1e-6 * (1 + std::fabs(fd)));
  }
}

TEST(TimeVaryingGain, MatchesTheDefinitionThroughPsiInverse) {
  // Definition 8 with Phi(tau) = alpha eta^-1 exp(-alpha tau):
  // psi(tau) = Tc eta^-1 (1 - exp(-alpha tau)), rho(tau) = 1 / (Tc Phi(tau)); kappa_hat(t) =
  // rho(psi^-1(t - t0)). Check the closed form against this composition.
  const TimeVaryingGain g{220.0, 0.016, 0.1, 0.0};
  const double eta = g.Eta();
  for (double s : {0.0, 0.01, 0.05, 0.09}) {
    const double tau = -std::log(1.0 - eta * s / g.Tc) / g.alpha_hat;  // psi^-1(s)
    const double phi = g.alpha_hat / eta * std::exp(-g.alpha_hat * tau);
    EXPECT_NEAR(g.Value(s), 1.0 / (g.Tc * phi), 1e-12 * g.Value(s));
  }
}

}  // namespace
}  // namespace ftc
