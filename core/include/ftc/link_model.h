#pragma once
// A model of the network between the processes of a run: each datagram is lost with
// probability `loss`, independently, from a seeded stream, so that the same seed loses the
// same datagrams (docs/dds.md, "Loss"). Pure: the draw is a function of (seed, stream, index),
// no hidden state. Used by `ftc run --network` through the DDS adapter's lossy transport.

#include <cstdint>

namespace ftc {

struct LinkModel {
  double loss = 0.0;       ///< probability that a datagram is lost, in [0, 1)
  std::uint64_t seed = 1;  ///< the same seed loses the same datagrams of the same stream
  [[nodiscard]] bool Lossless() const { return loss <= 0.0; }
};

/// splitmix64 (Steele, Lea, Flood 2014): a bijective 64-bit mix with good avalanche.
std::uint64_t SplitMix64(std::uint64_t x);

/// Whether datagram `index` of `stream` (one stream per sending process) is lost: a
/// Bernoulli(loss) draw from the top 53 bits of splitmix64(seed, stream, index).
bool Lost(const LinkModel& m, std::uint64_t stream, std::uint64_t index);

}  // namespace ftc
