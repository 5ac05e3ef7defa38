// The link model's loss draws: the fraction lost matches the probability (binomial bounds), the
// same seed and stream give the same draws, and streams and seeds are independent.
#include "ftc/link_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ftc {
namespace {

// splitmix64's published reference values (Vigna's splitmix64.c, state 0 then advanced by the
// golden gamma): the first three outputs of a generator seeded with 0.
TEST(SplitMix64, MatchesTheReferenceSequence) {
  EXPECT_EQ(SplitMix64(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(SplitMix64(0x9e3779b97f4a7c15ULL), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(SplitMix64(2 * 0x9e3779b97f4a7c15ULL), 0x06c45d188009454fULL);
}

TEST(LinkModel, LosesTheStatedFractionWithinFiveBinomialSigmas) {
  for (const double p : {0.01, 0.05, 0.1, 0.5}) {
    const LinkModel m{p, 7};
    const int n = 200000;
    int lost = 0;
    for (int i = 0; i < n; ++i) lost += Lost(m, 3, static_cast<std::uint64_t>(i)) ? 1 : 0;
    const double sigma = std::sqrt(n * p * (1 - p));
    EXPECT_NEAR(lost, n * p, 5 * sigma) << "p = " << p;
  }
}

TEST(LinkModel, SameSeedSameDrawsOtherSeedOrStreamOthers) {
  const LinkModel a{0.3, 11};
  const LinkModel b{0.3, 12};
  int same_seed = 0;
  int other_seed = 0;
  int other_stream = 0;
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::uint64_t>(i);
    same_seed += Lost(a, 1, k) == Lost(a, 1, k) ? 1 : 0;
    other_seed += Lost(a, 1, k) == Lost(b, 1, k) ? 1 : 0;
    other_stream += Lost(a, 1, k) == Lost(a, 2, k) ? 1 : 0;
  }
  EXPECT_EQ(same_seed, n);
  // Independent draws agree with probability 0.3^2 + 0.7^2 = 0.58.
  EXPECT_NEAR(other_seed, 0.58 * n, 5 * std::sqrt(n * 0.58 * 0.42));
  EXPECT_NEAR(other_stream, 0.58 * n, 5 * std::sqrt(n * 0.58 * 0.42));
}

TEST(LinkModel, LosslessLosesNothing) {
  const LinkModel m;
  for (std::uint64_t i = 0; i < 1000; ++i) EXPECT_FALSE(Lost(m, 0, i));
}

// Delay = delay +- jitter, uniform: within the range, with the uniform law's mean d and variance
// j^2 / 3 (each within five standard errors over 200000 draws), independent of the loss draw.
TEST(LinkModel, DelaysAreUniformAroundTheMeanAndIndependentOfLoss) {
  const LinkModel m{0.5, 3, 0.020, 0.010};
  const int n = 200000;
  double sum = 0.0;
  double sum2 = 0.0;
  double lo = 1.0;
  double hi = 0.0;
  double sum_lost = 0.0;
  int lost = 0;
  for (int i = 0; i < n; ++i) {
    const double d = Delay(m, 9, static_cast<std::uint64_t>(i));
    sum += d;
    sum2 += d * d;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    if (Lost(m, 9, static_cast<std::uint64_t>(i))) {
      sum_lost += d;
      ++lost;
    }
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  const double j2 = 0.010 * 0.010;
  EXPECT_GE(lo, 0.010);
  EXPECT_LT(hi, 0.030);
  EXPECT_NEAR(mean, 0.020, 5 * std::sqrt(j2 / 3 / n));
  // var of the sample variance of a uniform: (mu4 - sigma^4) / n, mu4 = j^4 / 5, sigma^2 = j^2 / 3.
  EXPECT_NEAR(var, j2 / 3, 5 * std::sqrt((j2 * j2 / 5 - j2 * j2 / 9) / n));
  // The datagrams lost have the same mean delay as all: the draws do not depend on each other.
  EXPECT_NEAR(sum_lost / lost, 0.020, 5 * std::sqrt(j2 / 3 / lost));
}

TEST(LinkModel, NoJitterIsAFixedDelay) {
  const LinkModel m{0.0, 1, 0.001, 0.0};
  for (std::uint64_t i = 0; i < 100; ++i) EXPECT_EQ(Delay(m, 0, i), 0.001);
  EXPECT_TRUE(m.Lossless());
  EXPECT_FALSE(m.Ideal());
  EXPECT_TRUE(LinkModel{}.Ideal());
}

}  // namespace
}  // namespace ftc
