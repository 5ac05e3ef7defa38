#pragma once
// Power functions used by every law of the paper.
//
//   [a]^r = |a|^r sign(a)                         (paper, Definition "barpow")
//   Psi(a) = (alpha a^p + beta a^q)^k,  a >= 0     (eq. (2), observer and controller)
//
// The exponents of the paper's example are 0.5, 1, 1.5, 2 and 3; its resolvents (observer.cc)
// add 1/3, 3/4, 4/3 and 4. Those are evaluated with sqrt, cbrt and products instead of std::pow
// (several times faster): the same function runs in every driver (in-process
// simulator, lock-step, real time), so results stay bit-identical across them, and the
// simulator meets its throughput target.

#include <cmath>

namespace ftc {

/// An exponent with a fast path for the values the paper uses.
class Exponent {
 public:
  enum class Kind {
    kZero,
    kOneThird,
    kHalf,
    kThreeQuarters,
    kOne,
    kFourThirds,
    kThreeHalves,
    kTwo,
    kThree,
    kFour,
    kGeneric
  };
  Exponent() = default;
  explicit Exponent(double value) : value_(value), kind_(Classify(value)) {}

  [[nodiscard]] double value() const { return value_; }
  [[nodiscard]] Kind kind() const { return kind_; }

  /// a^value for a >= 0.
  [[nodiscard]] double Apply(double a) const {
    switch (kind_) {
      case Kind::kZero:
        return 1.0;
      case Kind::kOneThird:
        return std::cbrt(a);
      case Kind::kHalf:
        return std::sqrt(a);
      case Kind::kThreeQuarters: {
        const double r = std::sqrt(a);
        return r * std::sqrt(r);
      }
      case Kind::kOne:
        return a;
      case Kind::kFourThirds:
        return a * std::cbrt(a);
      case Kind::kThreeHalves:
        return a * std::sqrt(a);
      case Kind::kTwo:
        return a * a;
      case Kind::kThree:
        return a * a * a;
      case Kind::kFour: {
        const double a2 = a * a;
        return a2 * a2;
      }
      case Kind::kGeneric:
        break;
    }
    return std::pow(a, value_);
  }

 private:
  static Kind Classify(double v) {
    if (v == 0.0) return Kind::kZero;
    if (v == 1.0 / 3.0) return Kind::kOneThird;
    if (v == 0.5) return Kind::kHalf;
    if (v == 0.75) return Kind::kThreeQuarters;
    if (v == 1.0) return Kind::kOne;
    if (v == 4.0 / 3.0) return Kind::kFourThirds;
    if (v == 1.5) return Kind::kThreeHalves;
    if (v == 2.0) return Kind::kTwo;
    if (v == 3.0) return Kind::kThree;
    if (v == 4.0) return Kind::kFour;
    return Kind::kGeneric;
  }
  double value_ = 1.0;
  Kind kind_ = Kind::kOne;
};

/// sign(a) with sign(0) = 0 (single-valued, as in the explicit laws).
inline double Sign(double a) {
  return (a > 0.0) ? 1.0 : ((a < 0.0) ? -1.0 : 0.0);
}

/// [a]^r = |a|^r sign(a).
inline double SignedPow(double a, const Exponent& r) {
  return Sign(a) * r.Apply(std::fabs(a));
}

/// Parameters rho = [alpha, beta, p, q, k] of eq. (2).
struct PqkParams {
  double alpha = 1.0;
  double beta = 1.0;
  double p = 0.5;
  double q = 2.0;
  double k = 1.0;
};

/// Psi(a) = (alpha a^p + beta a^q)^k for a >= 0, with the exponents pre-classified.
class Psi {
 public:
  Psi() = default;
  explicit Psi(const PqkParams& r) : alpha_(r.alpha), beta_(r.beta), p_(r.p), q_(r.q), k_(r.k) {}
  [[nodiscard]] double operator()(double a) const { return k_.Apply(alpha_ * p_.Apply(a) + beta_ * q_.Apply(a)); }
  [[nodiscard]] PqkParams params() const { return {alpha_, beta_, p_.value(), q_.value(), k_.value()}; }
  [[nodiscard]] double alpha() const { return alpha_; }
  [[nodiscard]] double beta() const { return beta_; }
  [[nodiscard]] const Exponent& p() const { return p_; }
  [[nodiscard]] const Exponent& q() const { return q_; }
  [[nodiscard]] const Exponent& k() const { return k_; }

 private:
  double alpha_ = 1.0;
  double beta_ = 1.0;
  Exponent p_{0.5};
  Exponent q_{2.0};
  Exponent k_{1.0};
};

}  // namespace ftc
