#pragma once
// A Fast DDS ChainingTransport that loses and delays datagrams on send, as a LinkModel says
// (seeded, so a run can be repeated draw for draw): `ftc run --network
// loss=5%,delay=20ms,jitter=10ms` without root, a kernel module or netem. It wraps the bus's
// UDPv4 transport. Each destination of a datagram is a link of its own, with its own draws (as
// `ftc simulate --network` models it). A lost datagram is reported as sent, as a lossy network
// would; a delayed one is copied and sent by the delay line's thread when it is due (datagrams
// may overtake each other, as on a network). Counters say how many were sent, lost, delayed.

#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>

#include <fastdds/rtps/common/Locator.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>

#include "ftc/link_model.h"

namespace ftc::bus {

struct LossCounters {
  std::atomic<std::uint64_t> sent{0};  ///< per destination
  std::atomic<std::uint64_t> lost{0};
  std::atomic<std::uint64_t> delayed{0};
};

/// The delayed datagrams of one participant, sent by a thread of its own when due. The bus
/// stops it (Stop) before it deletes its participant: a datagram still waiting then is dropped,
/// as one in flight when a process ends.
class DelayLine {
 public:
  DelayLine();
  ~DelayLine();
  DelayLine(const DelayLine&) = delete;
  DelayLine& operator=(const DelayLine&) = delete;
  /// Queues a copy of `data` for `destination`, to go through `low` at `due`. False once stopped.
  bool Push(std::chrono::steady_clock::time_point due, eprosima::fastrtps::rtps::SenderResource* low,
            const eprosima::fastrtps::rtps::octet* data, std::uint32_t size,
            const eprosima::fastrtps::rtps::Locator_t& destination);
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct LossyTransportDescriptor : public eprosima::fastdds::rtps::ChainingTransportDescriptor {
  LossyTransportDescriptor(std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> low, LinkModel m,
                           std::uint64_t stream_id)
      : ChainingTransportDescriptor(std::move(low)), model(m), stream(stream_id) {}
  eprosima::fastdds::rtps::TransportInterface* create_transport() const override;

  LinkModel model;
  std::uint64_t stream = 0;  ///< one per sending process: FNV-1a of its name
  std::shared_ptr<LossCounters> counters = std::make_shared<LossCounters>();
  std::shared_ptr<DelayLine> delays;  ///< set when the model delays
};

/// FNV-1a of a process name: the loss stream of that process.
std::uint64_t StreamOf(const std::string& name);

}  // namespace ftc::bus
