#include "ftc/power.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace ftc {
namespace {

// DivideBy3 replaces the hardware division in CbrtUpper's first guess (it vectorises): it must be
// exact, against the compiler's own n / 3, on the patterns the resolvent feeds it (the bits of
// positive doubles) and on any 64-bit value.
TEST(DivideBy3, EqualsIntegerDivisionExactly) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 2000000; ++i) {
    const std::uint64_t n = rng();
    ASSERT_EQ(DivideBy3(n), n / 3) << n;
    const std::uint64_t small = n >> (n % 64);  // every magnitude, not only 64-bit-wide values
    ASSERT_EQ(DivideBy3(small), small / 3) << small;
  }
  for (std::uint64_t n : {0ULL, 1ULL, 2ULL, 3ULL, 4ULL, 5ULL, 6ULL, 0x7FEFFFFFFFFFFFFFULL, 0xFFFFFFFFFFFFFFFFULL,
                          0xFFFFFFFFFFFFFFFEULL, 0x8000000000000000ULL, 0x5555555555555555ULL, 0xAAAAAAAAAAAAAAAAULL}) {
    EXPECT_EQ(DivideBy3(n), n / 3) << n;
  }
  for (std::uint64_t n = 0; n < 100000; ++n) ASSERT_EQ(DivideBy3(n), n / 3) << n;
}

// The resolvent's bracket needs an upper bound of cbrt(x) (docs/sampled-data.md, "Resolvent"):
// at or above libm's cbrt, and close to it. Three Newton steps from the bit-pattern guess leave
// up to 1.02e-12 over 1e-300..1e300 (measured where the first guess is worst); 2e-12 bounds it.
TEST(CbrtUpper, BoundsTheCubeRootFromAboveWithin2e12) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  for (int i = 0; i < 200000; ++i) {
    const double x = std::pow(10.0, exponent(rng));
    const double c = std::cbrt(x);
    const double u = CbrtUpper(x);
    ASSERT_GE(u, c) << x;
    ASSERT_LE(u, c * (1.0 + 2e-12)) << x;
  }
  EXPECT_EQ(CbrtUpper(0.0), 0.0);
  EXPECT_EQ(CbrtUpper(-8.0), 0.0);
  EXPECT_EQ(CbrtUpper(8e300), std::cbrt(8e300));  // libm from 1e300 on
}

// Sign is written without branches; its values are the paper's single-valued sign.
TEST(Sign, IsTheSingleValuedSignAndZeroForNaN) {
  EXPECT_EQ(Sign(2.5), 1.0);
  EXPECT_EQ(Sign(-1e-300), -1.0);
  EXPECT_EQ(Sign(std::numeric_limits<double>::infinity()), 1.0);
  EXPECT_EQ(Sign(-std::numeric_limits<double>::infinity()), -1.0);
  EXPECT_EQ(Sign(0.0), 0.0);
  EXPECT_EQ(Sign(-0.0), 0.0);
  EXPECT_FALSE(std::signbit(Sign(-0.0)));  // +0, as the former branches returned
  EXPECT_EQ(Sign(std::numeric_limits<double>::quiet_NaN()), 0.0);
}

// MinOf stands for std::fmin in the resolvent's bracket: equal wherever neither is NaN.
TEST(MinOf, EqualsFminOnNumbers) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int i = 0; i < 10000; ++i) {
    const double a = u(rng), b = u(rng);
    ASSERT_EQ(MinOf(a, b), std::fmin(a, b));
  }
  EXPECT_EQ(MinOf(1.0, std::numeric_limits<double>::quiet_NaN()), 1.0);
}

}  // namespace
}  // namespace ftc
