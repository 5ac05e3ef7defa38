#pragma once
// Bounded time-varying gain of the non-autonomous protocol (Section 5, Definition
// Definition 8, and the explicit form of the simulation section, docs/paper-notes.md item 6).
//
// With the exponential Phi_i(tau) = alpha_hat_i eta_i^-1 exp(-alpha_hat_i tau) and
// eta_i = eta_i(T) = 1 - exp(-alpha_hat_i T):
//
//   kappa_hat_i(t; t0, Tc_i, T) = eta_i / (alpha_hat_i (Tc_i - eta_i (t - t0)))
//                                     for t in [t0, t0 + eta_i Tc_i)
//                               = 1   otherwise.
//
// Inside the window d/dt kappa_hat = alpha_hat kappa_hat^2 (used as rho3' in eq. (47));
// 0 outside. The gain is bounded and increasing in the window: eta / (alpha_hat Tc) at t0, and
// eta / (alpha_hat Tc (1 - eta^2)) as t -> t0 + eta Tc, where it returns to 1.

namespace ftc {

struct TimeVaryingGain {
  double alpha_hat = 1.0;  ///< alpha_hat_i > 0, 1/s
  double T = 1.0;          ///< T_alpha / T_beta / T_gamma > 0 (tau-time horizon)
  double Tc = 1.0;         ///< T_c_i > 0, s
  double t0 = 0.0;         ///< window start, s

  [[nodiscard]] double Eta() const;                 ///< eta_i = 1 - exp(-alpha_hat T)
  [[nodiscard]] double WindowEnd() const;           ///< t0 + eta Tc
  [[nodiscard]] double Value(double t) const;       ///< kappa_hat(t)
  [[nodiscard]] double Derivative(double t) const;  ///< d kappa_hat / dt
  [[nodiscard]] double MaxValue() const;            ///< sup kappa_hat over the window
  /// The tau-time the window covers, tau = integral of kappa_hat dt over [t0, t0 + eta Tc):
  /// (1/alpha_hat) ln(1 / (1 - eta^2)) = T - ln(2 - e^{-alpha_hat T}) / alpha_hat, less than T.
  /// Theorem 5's observer bound t0 + eta Tc needs it to reach the deadline Tc that the
  /// autonomous gains are designed for (docs/paper-notes.md, "Theorem 5, corrected").
  [[nodiscard]] double TauCovered() const;
  [[nodiscard]] double MinValue() const;  ///< kappa_hat(t0)
};

/// The gain triple rho(t) = (rho1, rho2, rho3, rho3') a follower needs at time t.
/// For the autonomous protocol all are 1 (rho3' = 0).
struct GainSample {
  double rho1 = 1.0;
  double rho2 = 1.0;
  double rho3 = 1.0;
  double rho3_dot = 0.0;
};

/// The smallest horizon T (T_alpha, T_beta) whose window covers tau-time `tc` at `alpha_hat`:
/// TauCovered() = tc, that is T = -ln(1 - sqrt(1 - e^{-alpha_hat tc})) / alpha_hat (about
/// tc + ln 2 / alpha_hat once alpha_hat tc is large).
double SmallestCoveringHorizon(double alpha_hat, double tc);

}  // namespace ftc
