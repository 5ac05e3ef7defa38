#pragma once
// Fixed-time sliding-mode tracking controller (Theorem 4,
// eqs. (34), (35)) and its non-autonomous form (Theorem 5, eq.
// (47)).
//
// Tracking errors against the agent's own estimate: e_x = x_i - xh_i, e_v = v_i - vh_i.
//
//   sigma = e_v + [ [e_v]^2 + c1 (alpha1 e_x + beta1 [e_x]^3) ]^(1/2),   c1 = gamma1^2 / That_c1^2
//   upsilon(e_x, e_v) = -[ G2 Psi2(|sigma|) + (c1/2)(alpha1 + 3 beta1 e_x^2) + zeta_i ] sign(sigma)
//   Psi2(a) = (alpha2 a^p' + beta2 a^q')^k',   G2 = gamma2 / That_c2
//
// Non-autonomous (eq. (47)), rho3 = kappa_hat_3(t), rho3' its derivative:
//   u = rho3^2 upsilon(e_x, e_v / rho3) + (rho3' / rho3) e_v
// which is upsilon(e_x, e_v) outside the gain's window (rho3 = 1, rho3' = 0).
//
// On sigma = 0, e_v = -(gamma1 / (sqrt(2) That_c1)) (alpha1 |e_x| + beta1 |e_x|^3)^(1/2) sign(e_x):
// the reaching-then-sliding bound the construction guarantees is That_c2 + sqrt(2) That_c1
// (docs/paper-notes.md item 5), not That_c1 + That_c2 as the theorem states.

#include "ftc/power.h"

namespace ftc {

struct ControllerGains {
  double alpha1 = 0.25;
  double beta1 = 4.0;
  Psi psi2;           ///< (alpha2, beta2, p', q', k')
  double c1 = 1.0;    ///< gamma1^2 / That_c1^2, 1/s^2
  double g2 = 1.0;    ///< gamma2 / That_c2, 1/s
  double zeta = 0.0;  ///< zeta_i >= u0max + delta_i, m/s^2
  Psi surface;        ///< (alpha1 a + beta1 a^3)^(1/2): the surface's resolvent (implicit law)
};

/// Builds the gains from the theorem's parameters: c1 = gamma1^2/That_c1^2, G2 = gamma2/That_c2.
ControllerGains MakeControllerGains(double alpha1, double beta1, const PqkParams& rho2, double that_c1, double that_c2,
                                    double zeta);

/// sigma(e_x, e_v) of eq. (35).
double SlidingVariable(const ControllerGains& c, double ex, double ev);

/// upsilon(e_x, e_v) of eq. (34) (sign(0) = 0).
double Upsilon(const ControllerGains& c, double ex, double ev);

/// u of eq. (47): rho3^2 upsilon(e_x, e_v/rho3) + (rho3'/rho3) e_v.
double ControlLaw(const ControllerGains& c, double ex, double ev, double rho3, double rho3_dot);

/// Implicit controller C-ff (docs/sampled-data.md, "Controller"): the law evaluated at the predicted
/// end-of-period sliding variable, given the predicted errors at u = 0 (p_x, p_v), the current
/// e_x and e_v and the period h. Returns the control held over the period.
double ControlImplicit(const ControllerGains& c, double px, double pv, double ex, double ev, double rho3,
                       double rho3_dot, double h);

}  // namespace ftc
