#pragma once
// Time signals: the leader input u0(t) and the followers' disturbances Delta_i(t).
//
//   constant:   s(t) = value
//   sine:       s(t) = offset + amplitude sin(omega t + phase) [+ quadrature cos(omega t + phase)]
//   cosine:     s(t) = offset + amplitude cos(omega t + phase) [+ quadrature sin(omega t + phase)]
//               (paper: u0 = 4 cos(2t)). The quadrature term, 0 by default, lets a sinusoid of
//               any amplitude and phase be written over the same angle omega t + phase: what
//               `ftc verify` draws and writes back (A sin(th + psi) = A cos psi sin th + A sin psi cos th).
//   piecewise:  s(t) = values[m] for breaks[m-1] <= t < breaks[m]  (piecewise constant;
//               the last value holds after the last break)
//
// Units: the signal is an acceleration (m/s^2 for a position in m); t in s, omega in rad/s.

#include <string>
#include <vector>

namespace ftc {

struct Signal {
  enum class Kind { kConstant, kSine, kCosine, kPiecewise };
  Kind kind = Kind::kConstant;
  double value = 0.0;      ///< constant
  double amplitude = 0.0;  ///< sine / cosine
  double omega = 0.0;      ///< rad/s
  double phase = 0.0;      ///< rad
  double offset = 0.0;
  double quadrature = 0.0;     ///< sine / cosine: amplitude of the term in quadrature
  std::vector<double> breaks;  ///< piecewise: increasing switch times, size values.size() - 1
  std::vector<double> values;  ///< piecewise

  static Signal Constant(double v);
  static Signal Sine(double amplitude, double omega, double phase, double offset = 0.0);
  static Signal Cosine(double amplitude, double omega, double phase, double offset = 0.0);
};

/// s(t).
double Evaluate(const Signal& s, double t);

/// sup_t |s(t)|: the bound u0max or delta_i the signal really has.
double SupAbs(const Signal& s);

/// Kind name as written in scenario files.
std::string KindName(Signal::Kind k);

/// Errors naming `where` (e.g. "leader.input") for non-finite numbers or bad breaks.
std::vector<std::string> ValidateSignal(const Signal& s, const std::string& where);

}  // namespace ftc
