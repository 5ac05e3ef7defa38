#include "ftc/resolvent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ftc/controller.h"
#include "paper_gains.h"

namespace ftc {
namespace {

// Residual of w + c_psi Psi(|w|) sign(w) = r for w != 0.
double Residual(const Psi& psi, double w, double r, double c_psi, double c_zeta) {
  return w + c_psi * psi(std::fabs(w)) * Sign(w) + c_zeta * Sign(w) - r;
}

// Independent solver: plain bisection on the monotone map w -> w + c Psi(|w|) sign(w) + z sign(w).
double Bisect(const Psi& psi, double r, double c_psi, double c_zeta) {
  if (std::fabs(r) <= c_zeta) return 0.0;
  double lo = 0.0;
  double hi = std::fabs(r);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (Residual(psi, mid, std::fabs(r), c_psi, c_zeta) > 0)
      hi = mid;
    else
      lo = mid;
  }
  return Sign(r) * 0.5 * (lo + hi);
}

TEST(Resolvent, SolvesTheInclusionForWidelyVariedInputs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lr(-8.0, 4.0);
  for (const PqkParams p :
       {PqkParams{1.0, 2.0, 1.5, 3.0, 0.5}, PqkParams{0.25, 4.0, 1.0, 3.0, 0.5}, PqkParams{0.7, 1.3, 0.5, 2.5, 1.0}}) {
    const Psi psi(p);
    for (int trial = 0; trial < 2000; ++trial) {
      const double r = std::pow(10.0, lr(rng)) * (trial % 2 ? 1 : -1);
      const double c_psi = std::pow(10.0, lr(rng));
      const double c_zeta = (trial % 3 == 0) ? 0.0 : std::pow(10.0, lr(rng));
      const double w = Resolvent(psi, r, c_psi, c_zeta);
      if (std::fabs(r) <= c_zeta) {
        EXPECT_EQ(w, 0.0);
        continue;
      }
      ASSERT_NE(w, 0.0);
      EXPECT_EQ(Sign(w), Sign(r));
      // Newton stops at |g| <= 1e-14 R in the substituted variable; in w the residual is a few ulps of |r|.
      EXPECT_LE(std::fabs(Residual(psi, w, r, c_psi, c_zeta)), 1e-12 * std::fabs(r))
          << r << " " << c_psi << " " << c_zeta;
      EXPECT_NEAR(w, Bisect(psi, r, c_psi, c_zeta), 1e-12 * std::fabs(r) + 1e-300);
    }
  }
}

TEST(Resolvent, SetValuedBranch) {
  const Psi psi({1.0, 2.0, 1.5, 3.0, 0.5});
  EXPECT_EQ(Resolvent(psi, 0.3, 10.0, 0.3), 0.0);
  EXPECT_EQ(Resolvent(psi, -0.29, 10.0, 0.3), 0.0);
  EXPECT_NE(Resolvent(psi, 0.31, 10.0, 0.3), 0.0);
}

TEST(Resolvent, ZeroGainIsShrinkage) {
  const Psi psi({1.0, 2.0, 1.5, 3.0, 0.5});
  EXPECT_NEAR(Resolvent(psi, 2.0, 0.0, 0.5), 1.5, 1e-14);
  EXPECT_NEAR(Resolvent(psi, -2.0, 0.0, 0.5), -1.5, 1e-14);
}

using test::PaperController;

TEST(ImplicitController, SolvesTheImplicitLawOnBothBranches) {
  // docs/sampled-data.md, "Controller" with rho3 = 1: u in -[G2 Psi2(|s+|) + B0] Sgn(s+), s+ = sigma of the
  // nominal end-of-period errors (p_x + h^2 u / 2, p_v + h u). Either the end state lies on
  // sigma = 0 with |u| <= B0 (equivalent control, no switching), or s+ != 0 and u equals the
  // law at s+. Both branches must be exercised by the grid.
  const ControllerGains c = PaperController();
  int on_surface = 0;
  int off_surface = 0;
  for (double h : {1e-3, 1e-2}) {
    for (double ex : {-3.0, -0.05, 1e-4, 0.5, 4.0}) {
      const double ev_surface =
          -std::sqrt(c.c1 / 2) * std::sqrt(c.alpha1 * std::fabs(ex) + c.beta1 * std::pow(std::fabs(ex), 3)) * Sign(ex);
      for (double ev : {-2.0, -1e-3, 0.0, 3.0, ev_surface + 1e-3}) {
        const double px = ex + h * ev;
        const double pv = ev;
        const double u = ControlImplicit(c, px, pv, ex, ev, 1.0, 0.0, h);
        const double sp = SlidingVariable(c, px + 0.5 * h * h * u, pv + h * u);
        const double b0 = 0.5 * c.c1 * (c.alpha1 + 3 * c.beta1 * ex * ex) + c.zeta;
        ASSERT_TRUE(std::isfinite(u));
        if (std::fabs(u) <= b0) {
          ++on_surface;
          EXPECT_NEAR(sp, 0.0, 1e-9) << h << " " << ex << " " << ev;
        } else {
          ++off_surface;
          const double law = -(c.g2 * c.psi2(std::fabs(sp)) + b0) * Sign(sp);
          EXPECT_NEAR(u, law, 1e-9 * std::fabs(law)) << h << " " << ex << " " << ev;
          // Bounded: no deadbeat spike beyond the continuous law at the current state.
          EXPECT_LE(std::fabs(u), std::fabs(Upsilon(c, ex, ev)) * (1 + 1e-12) + 1e-12) << h << " " << ex << " " << ev;
        }
      }
    }
  }
  EXPECT_GT(on_surface, 3);
  EXPECT_GT(off_surface, 3);
}

TEST(ImplicitController, TendsToTheContinuousLawAsThePeriodShrinks) {
  // Consistency: far from the surface, as h -> 0 the implicit control tends to upsilon(e_x, e_v).
  const ControllerGains c = PaperController();
  const double ex = 0.8;
  const double ev = 2.0;
  const double u_cont = Upsilon(c, ex, ev);
  double prev_gap = 1e300;
  for (double h : {1e-2, 1e-3, 1e-4, 1e-5}) {
    const double u = ControlImplicit(c, ex + h * ev, ev, ex, ev, 1.0, 0.0, h);
    const double gap = std::fabs(u - u_cont);
    EXPECT_LT(gap, prev_gap);
    prev_gap = gap;
  }
  EXPECT_LT(prev_gap, 1e-3 * std::fabs(u_cont));
}

}  // namespace
}  // namespace ftc
