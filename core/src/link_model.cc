#include "ftc/link_model.h"

namespace ftc {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

namespace {
/// Uniform in [0, 1) from the top 53 bits of splitmix64(seed ^ salt, stream, index).
double Uniform(std::uint64_t seed, std::uint64_t salt, std::uint64_t stream, std::uint64_t index) {
  const std::uint64_t h = SplitMix64(SplitMix64(SplitMix64(seed ^ salt) ^ stream) ^ index);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}
constexpr std::uint64_t kDelaySalt = 0x5851f42d4c957f2dULL;  ///< any constant != 0 separates the draws
}  // namespace

bool Lost(const LinkModel& m, std::uint64_t stream, std::uint64_t index) {
  if (m.Lossless()) return false;
  return Uniform(m.seed, 0, stream, index) < m.loss;
}

double Delay(const LinkModel& m, std::uint64_t stream, std::uint64_t index) {
  if (m.jitter_s <= 0.0) return m.delay_s;
  return m.delay_s + m.jitter_s * (2.0 * Uniform(m.seed, kDelaySalt, stream, index) - 1.0);
}

}  // namespace ftc
