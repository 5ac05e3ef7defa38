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
  return eta / (alpha_hat * Tc * (1.0 - eta * eta));  // the limit as t -> t0 + eta Tc
}

double TimeVaryingGain::MinValue() const {
  return Eta() / (alpha_hat * Tc);
}

}  // namespace ftc
