// The network model's delay line (lossy_transport.h, docs/dds.md "Delay"): every datagram goes
// out once, in the order of its due time, never more than DelayLine's batch (50 us) before it
// is due; Stop drops what is still waiting. The wrapped transport is a fake SenderResource that
// records what it is given and when. The only timing asserted is "not early", which a slow
// machine cannot break; the generous "by then" bounds are there so a lost datagram fails
// instead of hanging.
#include <gtest/gtest.h>

#include <fastdds/rtps/network/SenderResource.h>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "ftc/dds/lossy_transport.h"

namespace ftc::bus {
namespace {

using Clock = std::chrono::steady_clock;
namespace rtps = eprosima::fastrtps::rtps;

class RecordingSender : public rtps::SenderResource {
 public:
  struct Sent {
    Clock::time_point at;
    std::vector<rtps::octet> data;
    std::uint32_t port;
  };
  RecordingSender() : SenderResource(LOCATOR_KIND_UDPv4) {
    send_lambda_ = [this](const rtps::octet* data, std::uint32_t size, rtps::LocatorsIterator* b,
                          rtps::LocatorsIterator* e, const Clock::time_point&) {
      std::lock_guard<std::mutex> lock(mutex_);
      for (; !(*b == *e); ++(*b)) sent_.push_back({Clock::now(), {data, data + size}, (**b).port});
      return true;
    };
  }
  std::vector<Sent> Wait(std::size_t n, Clock::duration at_most) {
    const auto until = Clock::now() + at_most;
    while (Clock::now() < until) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (sent_.size() >= n) return sent_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    return sent_;
  }

 private:
  std::mutex mutex_;
  std::vector<Sent> sent_;
};

rtps::Locator_t Port(std::uint32_t p) {
  rtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  l.port = p;
  return l;
}

TEST(DelayLine, SendsEachDatagramOnceInDueOrderAndNeverEarly) {
  RecordingSender low;
  DelayLine line;
  const auto t0 = Clock::now();
  // Pushed out of order; 7002 is due 20 us after 7001, within one batch.
  const std::vector<std::pair<std::uint32_t, int>> port_due_us{
      {7003, 30000}, {7001, 10000}, {7002, 10020}, {7000, 2000}};
  for (const auto& [port, due_us] : port_due_us) {
    const rtps::octet byte = static_cast<rtps::octet>(port - 7000);
    ASSERT_TRUE(line.Push(t0 + std::chrono::microseconds(due_us), &low, &byte, 1, Port(port)));
  }
  const auto sent = low.Wait(4, std::chrono::seconds(5));
  ASSERT_EQ(sent.size(), 4U);
  for (std::size_t n = 0; n < sent.size(); ++n) {
    EXPECT_EQ(sent[n].port, 7000 + n) << "in due order";
    ASSERT_EQ(sent[n].data.size(), 1U);
    EXPECT_EQ(sent[n].data[0], n) << "its own bytes (a copy, taken at Push)";
    int due_us = 0;
    for (const auto& [port, d] : port_due_us)
      if (port == sent[n].port) due_us = d;
    EXPECT_GE(sent[n].at, t0 + std::chrono::microseconds(due_us) - std::chrono::microseconds(50))
        << "port " << sent[n].port << " went out more than the batch before it was due";
  }
  EXPECT_EQ(low.Wait(5, std::chrono::milliseconds(50)).size(), 4U) << "each once";
}

TEST(DelayLine, StopDropsWhatIsStillWaitingAndRefusesMore) {
  RecordingSender low;
  DelayLine line;
  const rtps::octet byte = 1;
  ASSERT_TRUE(line.Push(Clock::now() + std::chrono::seconds(30), &low, &byte, 1, Port(7000)));
  const auto before = Clock::now();
  line.Stop();
  EXPECT_LT(Clock::now() - before, std::chrono::seconds(5)) << "Stop does not wait for the due time";
  EXPECT_FALSE(line.Push(Clock::now(), &low, &byte, 1, Port(7001)));
  EXPECT_TRUE(low.Wait(1, std::chrono::milliseconds(50)).empty());
}

}  // namespace
}  // namespace ftc::bus
