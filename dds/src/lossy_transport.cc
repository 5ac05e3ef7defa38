#include "ftc/dds/lossy_transport.h"

#include <fastdds/rtps/common/LocatorList.hpp>

#include <condition_variable>
#include <mutex>
#include <queue>
#include <string>
#include <thread>
#include <vector>

namespace ftc::bus {

namespace fr = eprosima::fastdds::rtps;

namespace {

/// Sends one datagram to one destination through the wrapped transport.
bool SendOne(eprosima::fastrtps::rtps::SenderResource* low, const eprosima::fastrtps::rtps::octet* data,
             std::uint32_t size, const eprosima::fastrtps::rtps::Locator_t& to,
             const std::chrono::steady_clock::time_point& timeout) {
  const std::vector<eprosima::fastrtps::rtps::Locator_t> one{to};
  eprosima::fastrtps::rtps::Locators b(one.begin());
  eprosima::fastrtps::rtps::Locators e(one.end());
  return low->send(data, size, &b, &e, timeout);
}

class LossyTransport : public fr::ChainingTransport {
 public:
  explicit LossyTransport(const LossyTransportDescriptor& d)
      : ChainingTransport(d), descriptor_(d), counters_(d.counters) {}

  fr::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  /// Each destination on its own: lost, delayed (queued on the delay line) or sent now.
  bool send(eprosima::fastrtps::rtps::SenderResource* low, const eprosima::fastrtps::rtps::octet* buffer,
            std::uint32_t size, fr::LocatorsIterator* begin, fr::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    bool ok = true;
    for (fr::LocatorsIterator& it = *begin; it != *end; ++it) {
      const eprosima::fastrtps::rtps::Locator_t& to = *it;
      const std::uint64_t index = counters_->sent.fetch_add(1, std::memory_order_relaxed);
      if (Lost(descriptor_.model, descriptor_.stream, index)) {
        counters_->lost.fetch_add(1, std::memory_order_relaxed);
        continue;  // gone on the wire: the sender cannot tell
      }
      const double delay = Delay(descriptor_.model, descriptor_.stream, index);
      if (delay > 0.0 && descriptor_.delays) {
        const auto due =
            std::chrono::steady_clock::now() +
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(delay));
        if (descriptor_.delays->Push(due, low, buffer, size, to)) {
          counters_->delayed.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
      }
      ok = SendOne(low, buffer, size, to, timeout) && ok;
    }
    return ok;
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

struct DelayLine::Impl {
  struct Datagram {
    std::chrono::steady_clock::time_point due;
    eprosima::fastrtps::rtps::SenderResource* low = nullptr;
    std::vector<eprosima::fastrtps::rtps::octet> data;
    eprosima::fastrtps::rtps::Locator_t to;
    bool operator<(const Datagram& o) const { return due > o.due; }  // the earliest on top
  };
  std::mutex mutex;
  std::condition_variable wake;
  std::priority_queue<Datagram> queue;
  bool stopped = false;
  std::thread thread;

  /// Datagrams due within this much of the one that woke the thread go out with it: one wake-up
  /// for a burst (a process sends an estimate to each neighbour at once), at most this early.
  static constexpr std::chrono::microseconds kBatch{50};

  void Run() {
    std::vector<Datagram> due_now;
    std::unique_lock<std::mutex> lock(mutex);
    while (!stopped) {
      if (queue.empty()) {
        wake.wait(lock);
        continue;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now < queue.top().due) {
        wake.wait_until(lock, queue.top().due);
        continue;
      }
      while (!queue.empty() && queue.top().due <= now + kBatch) {
        due_now.push_back(queue.top());
        queue.pop();
      }
      lock.unlock();  // the sends may take a while; Push goes on meanwhile
      for (const Datagram& d : due_now)
        SendOne(d.low, d.data.data(), static_cast<std::uint32_t>(d.data.size()), d.to,
                std::chrono::steady_clock::now() + std::chrono::milliseconds(10));
      due_now.clear();
      lock.lock();
    }
  }
};

DelayLine::DelayLine() : impl_(std::make_unique<Impl>()) {
  impl_->thread = std::thread([this] { impl_->Run(); });
}

DelayLine::~DelayLine() {
  Stop();
}

bool DelayLine::Push(std::chrono::steady_clock::time_point due, eprosima::fastrtps::rtps::SenderResource* low,
                     const eprosima::fastrtps::rtps::octet* data, std::uint32_t size,
                     const eprosima::fastrtps::rtps::Locator_t& destination) {
  bool earliest = false;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->stopped) return false;
    earliest = impl_->queue.empty() || due < impl_->queue.top().due;
    impl_->queue.push({due, low, std::vector<eprosima::fastrtps::rtps::octet>(data, data + size), destination});
  }
  // The thread sleeps until the earliest datagram is due; a later one does not need it awake
  // (a wake-up per datagram cost as much CPU as the sends: 1.8 s of system time in a 3 s run
  // of the paper's example at 1 kHz with 7 processes on 2 cores).
  if (earliest) impl_->wake.notify_one();
  return true;
}

void DelayLine::Stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->stopped && !impl_->thread.joinable()) return;
    impl_->stopped = true;
    while (!impl_->queue.empty()) impl_->queue.pop();  // in flight when the process ends: lost
  }
  impl_->wake.notify_one();
  if (impl_->thread.joinable()) impl_->thread.join();
}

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
