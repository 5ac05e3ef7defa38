#pragma once
// Settling-time constants of the paper.
//
// gamma(rho) (eq. (3), Theorem 1): for x' = -(alpha|x|^p + beta|x|^q)^k sign(x)
// with kp < 1 < kq, the settling time is bounded by
//
//   gamma(rho) = Gamma((1-kp)/(q-p)) Gamma((kq-1)/(q-p)) / (alpha^k Gamma(k) (q-p))
//                * (alpha/beta)^((1-kp)/(q-p)).
//
// gamma_1, gamma_2 (Theorem 4):
//   gamma_1 = Gamma(1/4)^2 / (2 alpha_1^(1/2) Gamma(1/2)) * (alpha_1/beta_1)^(1/4)
//           (= gamma(rho) with p = 1, q = 3, k = 1/2, alpha_1, beta_1),
//   gamma_2 = gamma(rho) with (alpha_2, beta_2, p', q', k').

#include "ftc/power.h"

namespace ftc {

/// gamma(rho). Requires alpha, beta, p, q, k > 0, q != p, kp < 1 < kq (checked by the caller;
/// returns NaN otherwise).
double GammaRho(const PqkParams& r);

/// gamma_1 of Theorem 4.
double Gamma1(double alpha1, double beta1);

/// gamma_2 of Theorem 4 (same as GammaRho).
double Gamma2(const PqkParams& r);

}  // namespace ftc
