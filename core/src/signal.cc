#include "ftc/signal.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ftc {

Signal Signal::Constant(double v) {
  Signal s;
  s.kind = Kind::kConstant;
  s.value = v;
  return s;
}

Signal Signal::Sine(double amplitude, double omega, double phase, double offset) {
  Signal s;
  s.kind = Kind::kSine;
  s.amplitude = amplitude;
  s.omega = omega;
  s.phase = phase;
  s.offset = offset;
  return s;
}

Signal Signal::Cosine(double amplitude, double omega, double phase, double offset) {
  Signal s = Sine(amplitude, omega, phase, offset);
  s.kind = Kind::kCosine;
  return s;
}

double Evaluate(const Signal& s, double t) {
  switch (s.kind) {
    case Signal::Kind::kConstant:
      return s.value;
    case Signal::Kind::kSine: {
      const double th = s.omega * t + s.phase;
      if (s.quadrature == 0.0) return s.offset + s.amplitude * std::sin(th);
      return s.offset + (s.amplitude * std::sin(th) + s.quadrature * std::cos(th));
    }
    case Signal::Kind::kCosine: {
      const double th = s.omega * t + s.phase;
      if (s.quadrature == 0.0) return s.offset + s.amplitude * std::cos(th);
      return s.offset + (s.amplitude * std::cos(th) + s.quadrature * std::sin(th));
    }
    case Signal::Kind::kPiecewise: {
      const auto it = std::upper_bound(s.breaks.begin(), s.breaks.end(), t);
      const auto m = static_cast<std::size_t>(it - s.breaks.begin());
      return m < s.values.size() ? s.values[m] : 0.0;
    }
  }
  return 0.0;
}

double SupAbs(const Signal& s) {
  switch (s.kind) {
    case Signal::Kind::kConstant:
      return std::fabs(s.value);
    case Signal::Kind::kSine:
    case Signal::Kind::kCosine:
      return s.omega == 0.0 ? std::fabs(Evaluate(s, 0.0)) : std::fabs(s.offset) + std::hypot(s.amplitude, s.quadrature);
    case Signal::Kind::kPiecewise: {
      double m = 0.0;
      for (double v : s.values) m = std::max(m, std::fabs(v));
      return m;
    }
  }
  return 0.0;
}

std::string KindName(Signal::Kind k) {
  switch (k) {
    case Signal::Kind::kConstant:
      return "constant";
    case Signal::Kind::kSine:
      return "sine";
    case Signal::Kind::kCosine:
      return "cosine";
    case Signal::Kind::kPiecewise:
      return "piecewise";
  }
  return "?";
}

std::vector<std::string> ValidateSignal(const Signal& s, const std::string& where) {
  std::vector<std::string> errors;
  auto finite = [&](double v, const char* name) {
    if (!std::isfinite(v)) {
      std::ostringstream o;
      o << where << "." << name << ": must be a finite number (got " << v << ")";
      errors.push_back(o.str());
    }
  };
  switch (s.kind) {
    case Signal::Kind::kConstant:
      finite(s.value, "value");
      break;
    case Signal::Kind::kSine:
    case Signal::Kind::kCosine:
      finite(s.amplitude, "amplitude");
      finite(s.omega, "omega");
      finite(s.phase, "phase");
      finite(s.offset, "offset");
      finite(s.quadrature, "quadrature");
      break;
    case Signal::Kind::kPiecewise:
      if (s.values.empty()) errors.push_back(where + ".segments: a piecewise signal needs at least one segment");
      if (s.breaks.size() + 1 != s.values.size() && !s.values.empty())
        errors.push_back(where + ".segments: every segment but the last needs an 'until' time");
      for (double v : s.values) finite(v, "segments.value");
      for (std::size_t m = 0; m < s.breaks.size(); ++m) {
        finite(s.breaks[m], "segments.until");
        if (m > 0 && !(s.breaks[m] > s.breaks[m - 1]))
          errors.push_back(where + ".segments: 'until' times must increase (segment " + std::to_string(m + 1) + ")");
      }
      break;
  }
  return errors;
}

}  // namespace ftc
