#include "ftc/link_model.h"

namespace ftc {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

bool Lost(const LinkModel& m, std::uint64_t stream, std::uint64_t index) {
  if (m.Lossless()) return false;
  const std::uint64_t h = SplitMix64(SplitMix64(SplitMix64(m.seed) ^ stream) ^ index);
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;  // uniform in [0, 1)
  return u < m.loss;
}

}  // namespace ftc
