#include "ftc/time_varying_gain.h"

#include <cmath>

namespace ftc {

double TimeVaryingGain::Eta() const {
  return -std::expm1(-alpha_hat * T);
}

double TimeVaryingGain::WindowEnd() const {
  return t0 + Eta() * Tc;
}

double TimeVaryingGain::Value(double t) const {
  const double eta = Eta();
  if (t < t0 || t >= t0 + eta * Tc) return 1.0;
  return eta / (alpha_hat * (Tc - eta * (t - t0)));
}

double TimeVaryingGain::Derivative(double t) const {
  const double eta = Eta();
  if (t < t0 || t >= t0 + eta * Tc) return 0.0;
  const double v = eta / (alpha_hat * (Tc - eta * (t - t0)));
  return alpha_hat * v * v;
}

double TimeVaryingGain::MaxValue() const {
  const double eta = Eta();
  // The limit as t -> t0 + eta Tc; 1 - eta^2 = e^{-aT} (2 - e^{-aT}) without cancellation (a
  // window that covers its deadline in tau-time has eta within 1e-30 of 1: 1 - eta * eta is 0).
  const double x = std::exp(-alpha_hat * T);
  return eta / (alpha_hat * Tc * x * (2.0 - x));
}

double TimeVaryingGain::TauCovered() const {
  // 1 - eta^2 = e^{-aT} (2 - e^{-aT}): tau = T - ln(2 - e^{-aT}) / a, no cancellation.
  return T - std::log(2.0 - std::exp(-alpha_hat * T)) / alpha_hat;
}

double SmallestCoveringHorizon(double alpha_hat, double tc) {
  // 1 - eta^2 = e^{-a tc}, eta = sqrt(1 - x): 1 - eta = x / (1 + sqrt(1 - x)) without cancellation.
  const double x = std::exp(-alpha_hat * tc);
  return -std::log(x / (1.0 + std::sqrt(1.0 - x))) / alpha_hat;
}

double TimeVaryingGain::MinValue() const {
  return Eta() / (alpha_hat * Tc);
}

}  // namespace ftc
