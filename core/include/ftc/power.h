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
#include <cstdint>
#include <cstring>
#include <limits>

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
    kInteger,  ///< 5, 6, ..., 16: products
    kGeneric
  };
  Exponent() = default;
  explicit Exponent(double value)
      : value_(value), kind_(Classify(value)), integer_(kind_ == Kind::kInteger ? static_cast<int>(value) : 0) {}

  [[nodiscard]] double value() const { return value_; }
  [[nodiscard]] Kind kind() const { return kind_; }
  /// The exponent of a kInteger (5 to 16), else 0.
  [[nodiscard]] int integer() const { return integer_; }
  [[nodiscard]] bool Fast() const { return kind_ != Kind::kGeneric; }
  /// Square roots and products only (no cube root): what vectorises.
  [[nodiscard]] bool SqrtAndProducts() const {
    return Fast() && kind_ != Kind::kOneThird && kind_ != Kind::kFourThirds;
  }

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
      case Kind::kInteger: {
        double r = a;
        for (int m = 1; m < integer_; ++m) r *= a;
        return r;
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
    if (v >= 5.0 && v <= 16.0 && v == static_cast<double>(static_cast<int>(v))) return Kind::kInteger;
    return Kind::kGeneric;
  }
  double value_ = 1.0;
  Kind kind_ = Kind::kOne;
  int integer_ = 0;
};

/// sign(a) with sign(0) = 0 (single-valued, as in the explicit laws); 0 for NaN. Written
/// without branches, so that it vectorises in the batched engine's lane loops.
inline double Sign(double a) {
  return static_cast<double>(static_cast<int>(a > 0.0) - static_cast<int>(a < 0.0));
}

/// [a]^r = |a|^r sign(a).
inline double SignedPow(double a, const Exponent& r) {
  return Sign(a) * r.Apply(std::fabs(a));
}

/// How Resolvent parametrises its Newton iteration. With a = |w|, s = a^(kp) and
/// n = (q - p)/(kp), the equation is  g(s) = s^(1/(kp)) + c_psi s (alpha + beta s^n)^k = R.
/// Newton runs in t with s = t^m, the smallest m of 1, 2, 3, 4, 6 for which A = m/(kp) and
/// M = m n are exponents evaluated with square roots and products (else m = 1): for the paper's observer
/// (p = 3/2, k = 1/2: kp = 3/4, n = 2) m = 3, a = t^4 and s^n = t^6, so that an iteration
/// takes a square root and products only.
struct ResolventPlan {
  double kp = 1.0, n = 1.0, k = 1.0, alpha = 1.0, beta = 1.0;
  double m = 1.0, big_a = 1.0, big_m = 1.0;  ///< m, A = m/(kp), M = m n
  Exponent t_m, t_a, t_big_m;                ///< t^m, t^A, t^M
  Exponent k_exp, kp_exp, s_to_t, cap_exp;   ///< ^k, ^(kp), ^(1/m), ^(1/(1 + n k))
};

/// floor(n / 3) with shifts and adds only, so that a lane loop vectorises it (a 64-bit integer
/// division does not). Hacker's Delight, section 10-18 ("divu3"), widened to 64 bits: q
/// approximates n (1/4 + 1/16)(1 + 1/16)(1 + 1/256)(1 + 2^-16)(1 + 2^-32) = n/3 (1 - 2^-64) from
/// below, and the remainder r = n - 3q (below 32) corrects it exactly (power_test.cc checks it).
[[gnu::always_inline]] inline std::uint64_t DivideBy3(std::uint64_t n) {
  std::uint64_t q = (n >> 2) + (n >> 4);
  q += q >> 4;
  q += q >> 8;
  q += q >> 16;
  q += q >> 32;
  const std::uint64_t r = n - ((q << 1) + q);
  return q + ((((r << 3) + (r << 1)) + r) >> 5);
}

/// CbrtUpper's iteration for 0 < x < 1e300, without branches (the batched engine inlines it
/// into lane loops). The bit pattern divided by 3 starts within a few per cent; three Newton
/// steps y <- (2y + x/y^2)/3, each >= cbrt(x) by the AM-GM inequality, come within 1.02e-12
/// (power_test.cc); the result is widened by 16 ulp against rounding.
[[gnu::always_inline]] inline double CbrtUpperIteration(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = DivideBy3(bits) + 0x2A9F7893782DA1CEULL;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int i = 0; i < 3; ++i) y = (2.0 * y + x / (y * y)) / 3.0;
  return y * (1.0 + 16.0 * std::numeric_limits<double>::epsilon());
}

/// A cube root from above, without libm: for the resolvent's initial bracket only (an upper
/// bound of the root is all it needs). 0 for x <= 0; libm's cbrt from 1e300 on.
inline double CbrtUpper(double x) {
  if (!(x > 0.0)) return 0.0;
  if (!(x < 1e300)) return std::cbrt(x);
  return CbrtUpperIteration(x);
}

/// min(a, b) as a select, which vectorises (std::fmin is a libm call in a lane loop). Equals
/// std::fmin for every a, b that are not NaN, and for b NaN; for a NaN it returns a.
[[gnu::always_inline]] inline double MinOf(double a, double b) {
  return b < a ? b : a;
}

/// a^e, or an upper bound of it within 1e-14 when e = 1/3 (CbrtUpper): for brackets.
inline double UpperPow(const Exponent& e, double a) {
  return e.kind() == Exponent::Kind::kOneThird ? CbrtUpper(a) : e.Apply(a);
}

/// Parameters rho = [alpha, beta, p, q, k] of eq. (2).
struct PqkParams {
  double alpha = 1.0;
  double beta = 1.0;
  double p = 0.5;
  double q = 2.0;
  double k = 1.0;
};

/// The plan of a Psi's resolvent (resolvent.h): m, A and M of ResolventPlan.
inline ResolventPlan MakeResolventPlan(PqkParams r) {
  ResolventPlan p;
  p.alpha = r.alpha;
  p.beta = r.beta;
  p.k = r.k;
  p.kp = r.k * r.p;
  p.n = (r.q - r.p) / p.kp;
  constexpr double kCandidates[] = {1.0, 2.0, 3.0, 4.0, 6.0};
  for (double m : kCandidates) {
    if (Exponent(m / p.kp).SqrtAndProducts() && Exponent(m * p.n).SqrtAndProducts()) {
      p.m = m;
      break;
    }
  }
  p.big_a = p.m / p.kp;
  p.big_m = p.m * p.n;
  p.t_m = Exponent(p.m);
  p.t_a = Exponent(p.big_a);
  p.t_big_m = Exponent(p.big_m);
  p.k_exp = Exponent(p.k);
  p.kp_exp = Exponent(p.kp);
  p.s_to_t = Exponent(1.0 / p.m);
  p.cap_exp = Exponent(1.0 / (1.0 + p.n * p.k));
  return p;
}

/// Psi(a) = (alpha a^p + beta a^q)^k for a >= 0, with the exponents pre-classified.
class Psi {
 public:
  Psi() = default;
  explicit Psi(const PqkParams& r)
      : alpha_(r.alpha), beta_(r.beta), p_(r.p), q_(r.q), k_(r.k), plan_(MakeResolventPlan(r)) {}
  [[nodiscard]] double operator()(double a) const { return k_.Apply(alpha_ * p_.Apply(a) + beta_ * q_.Apply(a)); }
  [[nodiscard]] PqkParams params() const { return {alpha_, beta_, p_.value(), q_.value(), k_.value()}; }
  [[nodiscard]] double alpha() const { return alpha_; }
  [[nodiscard]] double beta() const { return beta_; }
  [[nodiscard]] const Exponent& p() const { return p_; }
  [[nodiscard]] const Exponent& q() const { return q_; }
  [[nodiscard]] const Exponent& k() const { return k_; }
  [[nodiscard]] const ResolventPlan& plan() const { return plan_; }

 private:
  double alpha_ = 1.0;
  double beta_ = 1.0;
  Exponent p_{0.5};
  Exponent q_{2.0};
  Exponent k_{1.0};
  ResolventPlan plan_ = MakeResolventPlan(PqkParams{});
};

}  // namespace ftc
