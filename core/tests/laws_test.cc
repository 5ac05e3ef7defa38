#include <gtest/gtest.h>

#include <cmath>

#include "ftc/controller.h"
#include "ftc/observer.h"
#include "paper_gains.h"

namespace ftc {
namespace {

ObserverGains PaperObserver() {
  ObserverGains g;
  g.psi = Psi({1.0, 2.0, 1.5, 3.0, 0.5});
  g.kappa_x = 95.49;
  g.kappa_v = 859.44;
  g.zeta_x = 0.0;
  g.zeta_v = 4.0 / 859.44;
  return g;
}

using test::PaperController;

TEST(Observer, LocalSumsMatchTheDefinition) {
  const NeighbourEstimate nb[2] = {{1.0, 2.0, -1.0}, {0.5, 4.0, 3.0}};
  const LocalSums s = ComputeLocalSums(nb, 2, 2.0, -1.0, 0.5);
  EXPECT_DOUBLE_EQ(s.d, 3.5);
  EXPECT_DOUBLE_EQ(s.sx, 2.0 + 2.0 - 2.0);
  EXPECT_DOUBLE_EQ(s.sv, -1.0 + 1.5 + 1.0);
  const LocalSums no_leader = ComputeLocalSums(nb, 2, 0.0, 100.0, 100.0);
  EXPECT_DOUBLE_EQ(no_leader.d, 1.5);
}

TEST(Observer, InjectionHasTheSignOfTheLocalError) {
  // docs/paper-notes.md item 1: xh' - vh and vh' must have the sign of e = sum a_ij (xh_j - xh_i) + b (x0 - xh_i),
  // so the estimate moves toward its neighbours and the leader.
  const ObserverGains g = PaperObserver();
  const LeaderEstimate own{1.0, 2.0};
  for (double e : {-3.0, -0.1, 0.1, 3.0}) {
    const LocalSums s{1.0, own.xhat + e, own.vhat + e};
    const LeaderEstimate r = ObserverRate(g, s, own, 1.0, 1.0);
    EXPECT_EQ(Sign(r.xhat - own.vhat), Sign(e));
    EXPECT_EQ(Sign(r.vhat), Sign(e));
  }
  const LocalSums at_consensus{1.0, own.xhat, own.vhat};
  const LeaderEstimate r0 = ObserverRate(g, at_consensus, own, 1.0, 1.0);
  EXPECT_EQ(r0.xhat, own.vhat);
  EXPECT_EQ(r0.vhat, 0.0);
}

TEST(Observer, InjectionGrowsWithTheError) {
  const ObserverGains g = PaperObserver();
  const LeaderEstimate own{0.0, 0.0};
  double prev = 0.0;
  for (double e = 0.01; e < 100.0; e *= 1.7) {
    const double rate = ObserverRate(g, {1.0, e, e}, own, 1.0, 1.0).vhat;
    EXPECT_GT(rate, prev);
    prev = rate;
  }
}

TEST(Observer, TimeVaryingGainScalesOnlyThePowerTerm) {
  // eq. (45): rho kappa [Psi + zeta / rho] = kappa [rho Psi + zeta].
  const ObserverGains g = PaperObserver();
  const LocalSums s{1.0, 0.3, 0.2};
  const LeaderEstimate own{0.0, 0.0};
  const double e = 0.2;
  const double expected = g.kappa_v * (0.25 * g.psi(e) + g.zeta_v);
  EXPECT_DOUBLE_EQ(ObserverRate(g, s, own, 0.25, 1.0).vhat, expected);
}

TEST(Controller, SlidingVariableVanishesOnTheSurface) {
  const ControllerGains c = PaperController();
  for (double ex : {-5.0, -0.3, 0.0, 0.02, 2.0}) {
    // docs/paper-notes.md item 5: on sigma = 0, e_v = -sqrt(c1/2) (alpha1 |e_x| + beta1 |e_x|^3)^(1/2) sign(e_x).
    const double ev =
        -std::sqrt(c.c1 / 2.0) * std::sqrt(c.alpha1 * std::fabs(ex) + c.beta1 * std::pow(std::fabs(ex), 3)) * Sign(ex);
    EXPECT_NEAR(SlidingVariable(c, ex, ev), 0.0, 1e-12 * (1.0 + std::fabs(ev)));
  }
}

TEST(Controller, ControlOpposesTheSlidingVariable) {
  const ControllerGains c = PaperController();
  for (double ex : {-2.0, -0.1, 0.0, 0.1, 2.0}) {
    for (double ev : {-3.0, -0.2, 0.2, 3.0}) {
      const double sigma = SlidingVariable(c, ex, ev);
      const double u = Upsilon(c, ex, ev);
      if (sigma != 0.0) {
        EXPECT_EQ(Sign(u), -Sign(sigma));
        // |u| >= zeta_i: the switching term dominates the disturbance u0max + delta_i.
        EXPECT_GE(std::fabs(u), c.zeta);
      }
    }
  }
}

TEST(Controller, SlidingVariableIncreasesWithVelocityError) {
  const ControllerGains c = PaperController();
  double prev = -1e300;
  for (double ev = -5.0; ev <= 5.0; ev += 0.05) {
    const double s = SlidingVariable(c, 0.4, ev);
    EXPECT_GT(s, prev);
    prev = s;
  }
}

TEST(Controller, NonAutonomousLawReducesToUpsilonOutsideTheWindow) {
  const ControllerGains c = PaperController();
  EXPECT_EQ(ControlLaw(c, 0.3, -0.2, 1.0, 0.0), Upsilon(c, 0.3, -0.2));
  // Inside: rho3^2 upsilon(e_x, e_v/rho3) + rho3'/rho3 e_v (eq. (47)).
  const double rho = 0.4;
  const double rho_dot = 0.1;
  EXPECT_DOUBLE_EQ(ControlLaw(c, 0.3, -0.2, rho, rho_dot),
                   rho * rho * Upsilon(c, 0.3, -0.2 / rho) + rho_dot / rho * -0.2);
}

}  // namespace
}  // namespace ftc
