#include "ftc/dds/lossy_transport.h"

#include <string>

namespace ftc::bus {

namespace fr = eprosima::fastdds::rtps;

namespace {

class LossyTransport : public fr::ChainingTransport {
 public:
  explicit LossyTransport(const LossyTransportDescriptor& d)
      : ChainingTransport(d), descriptor_(d), counters_(d.counters) {}

  fr::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(eprosima::fastrtps::rtps::SenderResource* low, const eprosima::fastrtps::rtps::octet* buffer,
            std::uint32_t size, fr::LocatorsIterator* begin, fr::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    const std::uint64_t index = counters_->sent.fetch_add(1, std::memory_order_relaxed);
    if (Lost(descriptor_.model, descriptor_.stream, index)) {
      counters_->lost.fetch_add(1, std::memory_order_relaxed);
      return true;  // gone on the wire: the sender cannot tell
    }
    return low->send(buffer, size, begin, end, timeout);
  }

  void receive(fr::TransportReceiverInterface* next, const eprosima::fastrtps::rtps::octet* buffer, std::uint32_t size,
               const eprosima::fastrtps::rtps::Locator_t& local,
               const eprosima::fastrtps::rtps::Locator_t& remote) override {
    next->OnDataReceived(buffer, size, local, remote);
  }

 private:
  LossyTransportDescriptor descriptor_;
  std::shared_ptr<LossCounters> counters_;
};

}  // namespace

fr::TransportInterface* LossyTransportDescriptor::create_transport() const {
  return new LossyTransport(*this);
}

std::uint64_t StreamOf(const std::string& name) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace ftc::bus
