#pragma once
// A Fast DDS ChainingTransport that loses datagrams on send, as a LinkModel says (seeded, so a
// run can be repeated loss for loss): `ftc run --network loss=0.01,seed=7` without root, a
// kernel module or netem. It wraps the bus's UDPv4 transport; a lost datagram is reported as
// sent, as a lossy network would. Counters say how many were sent and lost.

#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>

#include <atomic>
#include <cstdint>
#include <memory>

#include "ftc/link_model.h"

namespace ftc::bus {

struct LossCounters {
  std::atomic<std::uint64_t> sent{0};
  std::atomic<std::uint64_t> lost{0};
};

struct LossyTransportDescriptor : public eprosima::fastdds::rtps::ChainingTransportDescriptor {
  LossyTransportDescriptor(std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> low, LinkModel m,
                           std::uint64_t stream_id)
      : ChainingTransportDescriptor(std::move(low)), model(m), stream(stream_id) {}
  eprosima::fastdds::rtps::TransportInterface* create_transport() const override;

  LinkModel model;
  std::uint64_t stream = 0;  ///< one per sending process: FNV-1a of its name
  std::shared_ptr<LossCounters> counters = std::make_shared<LossCounters>();
};

/// FNV-1a of a process name: the loss stream of that process.
std::uint64_t StreamOf(const std::string& name);

}  // namespace ftc::bus
