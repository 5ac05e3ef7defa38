#pragma once
// A model of the network between the processes of a run: each datagram is lost with
// probability `loss`, and one that is not is delayed by `delay` +- `jitter` (uniform), all
// independently, from a seeded stream, so that the same seed loses and delays the same
// datagrams (docs/dds.md, "Loss and delay"). Pure: every draw is a function of (seed, stream,
// index), no hidden state. Used by `ftc run --network` through the DDS adapter's lossy
// transport, and by `ftc simulate --network` (core/networked_simulator.h).

#include <cstdint>

namespace ftc {

struct LinkModel {
  double loss = 0.0;       ///< probability that a datagram is lost, in [0, 1)
  std::uint64_t seed = 1;  ///< the same seed loses the same datagrams of the same stream
  double delay_s = 0.0;    ///< mean one-way delay added to every datagram [s], >= 0
  double jitter_s = 0.0;   ///< half-width of the uniform spread around delay_s [s], in [0, delay_s]
  [[nodiscard]] bool Lossless() const { return loss <= 0.0; }
  [[nodiscard]] bool Delayless() const { return delay_s <= 0.0 && jitter_s <= 0.0; }
  /// Neither loses nor delays: the network as it is.
  [[nodiscard]] bool Ideal() const { return Lossless() && Delayless(); }
};

/// splitmix64 (Steele, Lea, Flood 2014): a bijective 64-bit mix with good avalanche.
std::uint64_t SplitMix64(std::uint64_t x);

/// Whether datagram `index` of `stream` (one stream per sending process) is lost: a
/// Bernoulli(loss) draw from the top 53 bits of splitmix64(seed, stream, index).
bool Lost(const LinkModel& m, std::uint64_t stream, std::uint64_t index);

/// The delay of datagram `index` of `stream` [s]: delay_s + jitter_s (2 u - 1), u uniform in
/// [0, 1) from a draw independent of Lost's (another salt of the same hash).
double Delay(const LinkModel& m, std::uint64_t stream, std::uint64_t index);

}  // namespace ftc
