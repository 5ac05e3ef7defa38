// Two participants in one process on loopback: samples arrive, partitions isolate runs, and a
// keyed topic with more than 10 instances does not stall (Fast DDS 2.9 rejects the 11th instance under its default
// resource limits).
#include "ftc/dds/bus.h"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <limits>
#include <set>
#include <thread>

#include "ftc/dds/node.h"
#include "ftc/dds/translate.h"

namespace ftc::bus {
namespace {

using Clock = std::chrono::steady_clock;

BusOptions Options(const std::string& partition) {
  BusOptions o;
  o.domain = 200 + static_cast<int>(::getpid() % 30);
  o.partition = partition;
  // Fast DDS 2.9 numbers a process's participants 0, 1, 2, ... without reusing the numbers of
  // those deleted, and unicast discovery on loopback probes the ports of the first
  // max_participants: this test program makes about 20 in all.
  o.max_participants = 32;
  return o;
}

/// Polled, never a Bus::WaitUntil predicate: Matched() takes Fast DDS's entity locks, which a
/// delivery inside this process holds while it takes the bus mutex (TSan: lock-order inversion).
template <typename W, typename R>
bool WaitMatched(W& w, R& r) {
  for (int i = 0; i < 200 && (w.Matched() < 1 || r.Matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return w.Matched() >= 1 && r.Matched() >= 1;
}

TEST(Bus, LockstepSamplesArriveInOrder) {
  Bus a(Options("bus-test"));
  Bus b(Options("bus-test"));
  auto w = a.MakeWriter<ftc_msgs::Estimate>("t/est", Qos::kLockstep);
  auto r = b.MakeReader<ftc_msgs::Estimate>("t/est", Qos::kLockstep);
  for (int i = 0; i < 200 && (w->Matched() < 1 || r->Matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(w->Matched(), 1);
  const std::int64_t before = WallClockNs();
  for (long long k = 0; k < 20; ++k)
    ASSERT_TRUE(w->Write(ToMsg(1, k, LeaderEstimate{0.5 * static_cast<double>(k), 1.0}, WallClockNs())));
  ASSERT_TRUE(b.WaitUntil(Clock::now() + std::chrono::seconds(10), [&] { return r->size() >= 20; }));
  auto lock = b.Lock();
  // Each sample says when it arrived, on this machine's wall clock: after it was sent (its
  // source stamp, the same clock here) and by now.
  const std::int64_t after = WallClockNs();
  for (std::size_t i = 0; i < r->size(); ++i) {
    EXPECT_GE((*r)[i].source_ns, before);
    EXPECT_GE((*r)[i].arrived_ns, (*r)[i].source_ns);
    EXPECT_LE((*r)[i].arrived_ns, after);
  }
  for (long long k = 0; k < 20; ++k) {
    ftc_msgs::Estimate e;
    ASSERT_TRUE(TakePeriod(*r, k, &e));
    EXPECT_EQ(e.xhat()[0], 0.5 * static_cast<double>(k));
  }
  lock.unlock();
  b.Shutdown();
  a.Shutdown();
}

// Reliable writers heartbeat every 0.1 s on loopback and every 0.02 s on a network, unless told
// otherwise, with NACK suppression at half of it; the benchmark baseline keeps Fast DDS's 3 s.
TEST(Bus, ReliableWritersHeartbeatByDiscovery) {
  BusOptions net = Options("hb-test");
  net.discovery = Discovery::kMulticast;
  EXPECT_EQ(HeartbeatPeriod(Options("hb-test")), 0.1);
  EXPECT_EQ(HeartbeatPeriod(net), 0.02);
  net.heartbeat_period_s = 0.25;
  EXPECT_EQ(HeartbeatPeriod(net), 0.25);
  // From the QoS a writer gets (no participant: each one would take a participant id of this
  // process, and the later tests' participants would fall outside the ids probed).
  auto timing = [](const BusOptions& o) {
    const auto times = WriterQos(Qos::kLockstep, 1, o).reliable_writer_qos().times;
    return std::make_pair(times.heartbeatPeriod.to_ns(), times.nackSupressionDuration.to_ns());
  };
  EXPECT_EQ(timing(Options("hb-test")), std::make_pair(std::int64_t{100000000}, std::int64_t{50000000}));
  BusOptions fast = Options("hb-test");
  fast.heartbeat_period_s = 0.02;
  EXPECT_EQ(timing(fast), std::make_pair(std::int64_t{20000000}, std::int64_t{10000000}));
  BusOptions raw = Options("hb-test");
  raw.fastdds_default_timing = true;
  EXPECT_EQ(timing(raw).first, std::int64_t{3000000000});
  // Any discovery whose every interface is 127.0.0.1 (a one-machine inventory, a Discovery
  // Server beside the agents) is loopback: the loopback heartbeat, and lock-step stays reliable.
  BusOptions local = Options("hb-test");
  local.discovery = Discovery::kServer;
  local.discovery_server = "127.0.0.1:11811";
  local.interfaces = {"127.0.0.1"};
  EXPECT_TRUE(OnLoopback(local));
  EXPECT_EQ(timing(local).first, std::int64_t{100000000});
  local.interfaces = {"10.0.0.2", "127.0.0.1"};  // a host's address: datagrams may be lost
  EXPECT_FALSE(OnLoopback(local));
  EXPECT_EQ(timing(local).first, std::int64_t{20000000});
  local.interfaces.clear();  // every interface
  EXPECT_FALSE(OnLoopback(local));
}

// Where a datagram may be lost (off loopback, or a lossy model), lock-step data is best effort
// and ftc's agents repair it by resending (LockstepResends); run control and status stay
// reliable everywhere, and on loopback lock-step stays reliable (nothing is lost there).
TEST(Bus, LockstepIsBestEffortWhereDatagramsMayBeLost) {
  auto kind = [](Qos q, const BusOptions& o) { return WriterQos(q, 4, o).reliability().kind; };
  const BusOptions loopback = Options("be-test");
  BusOptions lossy = Options("be-test");
  lossy.network.loss = 0.01;
  BusOptions network = Options("be-test");
  network.discovery = Discovery::kPeers;
  network.interfaces = {"10.0.0.2"};
  EXPECT_FALSE(LockstepResends(loopback));
  EXPECT_TRUE(LockstepResends(lossy));
  EXPECT_TRUE(LockstepResends(network));
  EXPECT_EQ(kind(Qos::kLockstep, loopback), fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(kind(Qos::kLockstep, lossy), fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(kind(Qos::kLockstep, network), fdds::BEST_EFFORT_RELIABILITY_QOS);
  for (const BusOptions& o : {loopback, lossy, network}) {
    EXPECT_EQ(kind(Qos::kCommand, o), fdds::RELIABLE_RELIABILITY_QOS);
    EXPECT_EQ(kind(Qos::kStatus, o), fdds::RELIABLE_RELIABILITY_QOS);
  }
  BusOptions raw = lossy;  // the raw-ring benchmark keeps Fast DDS's reliable defaults
  raw.fastdds_default_timing = true;
  EXPECT_FALSE(LockstepResends(raw));
}

// A writer that keeps its last samples writes them again, oldest first; the reader then holds
// copies, and TakePeriod takes each period once and drops its copies.
TEST(Bus, AWriterResendsItsLastSamplesAndTakePeriodDropsTheCopies) {
  Bus a(Options("bus-resend"));
  Bus b(Options("bus-resend"));
  auto w = a.MakeWriter<ftc_msgs::Estimate>("t/resend", Qos::kLockstep);
  auto r = b.MakeReader<ftc_msgs::Estimate>("t/resend", Qos::kLockstep);
  ASSERT_TRUE(WaitMatched(*w, *r));
  w->KeepForResend(2);
  for (long long k = 0; k < 3; ++k)
    ASSERT_TRUE(w->Write(ToMsg(1, k, LeaderEstimate{0.5 * static_cast<double>(k), 1.0}, WallClockNs())));
  EXPECT_EQ(w->Resend(), 2);  // periods 1 and 2
  ASSERT_TRUE(b.WaitUntil(Clock::now() + std::chrono::seconds(10), [&] { return r->size() >= 5; }));
  auto lock = b.Lock();
  std::vector<long long> order;
  for (std::size_t i = 0; i < r->size(); ++i) order.push_back((*r)[i].sample.step());
  EXPECT_EQ(order, (std::vector<long long>{0, 1, 2, 1, 2}));
  for (long long k = 0; k < 3; ++k) {
    ftc_msgs::Estimate e;
    ASSERT_TRUE(TakePeriod(*r, k, &e)) << k;
    EXPECT_EQ(e.xhat()[0], 0.5 * static_cast<double>(k));
  }
  EXPECT_TRUE(r->empty()) << "a copy was left behind";
  lock.unlock();
  b.Shutdown();
  a.Shutdown();
}

// A resent copy of period k may queue behind a sample of k + 1: TakePeriod still finds it, and
// leaves k + 1 for the next period.
TEST(TakePeriod, FindsAPeriodBehindALaterOneAndKeepsTheLater) {
  Reader<ftc_msgs::Estimate> r(16);
  for (long long k : {3, 5, 4, 5, 4}) r.Inject(ToMsg(1, k, LeaderEstimate{static_cast<double>(k), 0.0}, 0), 0);
  ftc_msgs::Estimate e;
  ASSERT_TRUE(TakePeriod(r, 4, &e));
  EXPECT_EQ(e.step(), 4);
  EXPECT_EQ(e.xhat()[0], 4.0);
  ASSERT_EQ(r.size(), 2u);  // 3 is older, the copy of 4 is dropped: 5 and its copy remain
  EXPECT_EQ(r.front().sample.step(), 5);
  EXPECT_FALSE(TakePeriod(r, 6, &e));
  EXPECT_TRUE(r.empty());
}

// The listener wakes a waiting loop only when the loop's predicate holds: a wait for the 5th
// sample returns once the 5th arrived (not at the first), and a second thread waiting on the
// same bus for something else is still woken (the fallback for more than one waiter).
TEST(Bus, ListenerWakesTheWaiterWhenItsPredicateHolds) {
  Bus a(Options("bus-wake"));
  Bus b(Options("bus-wake"));
  auto w = a.MakeWriter<ftc_msgs::Estimate>("t/wake", Qos::kLockstep);
  auto r = b.MakeReader<ftc_msgs::Estimate>("t/wake", Qos::kLockstep);
  auto w2 = a.MakeWriter<ftc_msgs::Control>("t/wake2", Qos::kLockstep);
  auto r2 = b.MakeReader<ftc_msgs::Control>("t/wake2", Qos::kLockstep);
  for (int i = 0; i < 200 && (w->Matched() < 1 || r->Matched() < 1 || w2->Matched() < 1 || r2->Matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(w2->Matched(), 1);
  std::atomic<bool> other_done{false};
  std::thread other(
      [&] { other_done = b.WaitUntil(Clock::now() + std::chrono::seconds(10), [&] { return !r2->empty(); }); });
  std::thread writer([&] {
    for (long long k = 0; k < 5; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      (void)w->Write(ToMsg(1, k, LeaderEstimate{1.0, 1.0}, WallClockNs()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    (void)w2->Write(ToControlMsg(1, 0, 2.0, WallClockNs()));
  });
  std::size_t seen = 0;
  int on_waiter = 0;  // predicate evaluations on this thread: at entry and after the one wake-up
  const auto me = std::this_thread::get_id();
  ASSERT_TRUE(b.WaitUntil(Clock::now() + std::chrono::seconds(10), [&] {
    if (std::this_thread::get_id() == me) ++on_waiter;
    seen = r->size();
    return seen >= 5;
  }));
  EXPECT_EQ(seen, 5u);
  // One wake-up per sample would make at least 6; spurious wake-ups are rare, hence <= 4.
  EXPECT_LE(on_waiter, 4);
  writer.join();
  other.join();
  EXPECT_TRUE(other_done.load());
  b.Shutdown();
  a.Shutdown();
}

// A waiter whose predicate only one reader can change (WaitUntil's `only`) is not evaluated
// on deliveries to any other reader: an agent host's watchers cost a data sample nothing.
TEST(Bus, AWaiterForOneReaderIsNotEvaluatedOnOthersDeliveries) {
  Bus a(Options("bus-only"));
  Bus b(Options("bus-only"));
  auto w = a.MakeWriter<ftc_msgs::Estimate>("t/data", Qos::kLockstep);
  auto r = b.MakeReader<ftc_msgs::Estimate>("t/data", Qos::kLockstep);
  auto wc = a.MakeWriter<ftc_msgs::Control>("t/control", Qos::kLockstep);
  auto rc = b.MakeReader<ftc_msgs::Control>("t/control", Qos::kLockstep);
  for (int i = 0; i < 200 && (w->Matched() < 1 || r->Matched() < 1 || wc->Matched() < 1 || rc->Matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(wc->Matched(), 1);
  std::atomic<int> evaluated{0};  // under the bus mutex: every evaluation, on any thread
  std::thread writer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (long long k = 0; k < 20; ++k) (void)w->Write(ToMsg(1, k, LeaderEstimate{1.0, 1.0}, WallClockNs()));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    (void)wc->Write(ToControlMsg(1, 0, 2.0, WallClockNs()));
  });
  ASSERT_TRUE(b.WaitUntil(
      Clock::now() + std::chrono::seconds(10),
      [&] {
        ++evaluated;
        return !rc->empty();
      },
      rc.get()));
  writer.join();
  EXPECT_EQ(r->size(), 20u);  // the data samples did arrive, while the waiter waited
  // At entry, on the control delivery, after the wake-up (a spurious wake-up or two at most);
  // each of the 20 data deliveries would add one.
  EXPECT_LE(evaluated.load(), 5);
  b.Shutdown();
  a.Shutdown();
}

// Real-time inputs use the newest sample of period <= k; a sample of a later period (a
// neighbour that already ran this period) stays queued for the next one.
TEST(RealtimeInput, TakesTheSampleOfItsPeriodAndKeepsNewerOnes) {
  Reader<ftc_msgs::Estimate> r(4);
  for (long long k : {3, 4, 5})
    r.Inject(ToMsg(2, k, LeaderEstimate{static_cast<double>(k), 0.0}, 0), 100 * k, {}, 100 * k + 7 * k);
  RealtimeInput<ftc_msgs::Estimate> in(&r, "ftc/est/2", 2);
  EXPECT_TRUE(in.Fresh(4));
  EXPECT_FALSE(in.Fresh(6));
  in.Take(4);
  ASSERT_TRUE(in.held.valid);
  EXPECT_EQ(in.held.sample.step(), 4);
  EXPECT_EQ(in.held.source_ns, 400);
  EXPECT_EQ(in.held.arrived_ns, 428);  // its own arrival, for its transit
  ASSERT_EQ(r.size(), 1u);             // period 5 waits for period 5
  in.Take(4);                          // nothing of period <= 4 left: the held sample stays
  EXPECT_EQ(in.held.sample.step(), 4);
  // A sample that fails its check is dropped and counted, the held one stays.
  r.RemoveIf([](const auto&) { return true; });
  r.Inject(ToMsg(3, 5, LeaderEstimate{9.0, 0.0}, 0), 500);  // wrong sender for ftc/est/2
  in.Take(5);
  EXPECT_EQ(in.rejected, 1);
  EXPECT_EQ(in.held.sample.step(), 4);
}

// The plant waits for the control of its period itself: with a control lead the next periods'
// controls are queued already, and they must not end the wait (Fresh would).
TEST(RealtimeInput, ArrivedWantsThatPeriodNotALaterOne) {
  Reader<ftc_msgs::Estimate> r(8);
  RealtimeInput<ftc_msgs::Estimate> in(&r, "ftc/est/2", 2);
  for (long long k : {6, 7}) r.Inject(ToMsg(2, k, LeaderEstimate{1.0, 0.0}, 0), 100 * k);
  EXPECT_TRUE(in.Fresh(5));
  EXPECT_FALSE(in.Arrived(5));
  r.Inject(ToMsg(3, 5, LeaderEstimate{1.0, 0.0}, 0), 500);  // period 5, from the wrong sender
  EXPECT_FALSE(in.Arrived(5));
  r.Inject(ToMsg(2, 5, LeaderEstimate{1.0, 0.0}, 0), 500);
  EXPECT_TRUE(in.Arrived(5));
  in.Take(5);
  EXPECT_TRUE(in.Arrived(5));  // held
  EXPECT_TRUE(in.Arrived(6));  // queued
  EXPECT_FALSE(in.Arrived(8));
}

TEST(RealtimeInput, AForgedSampleNeitherDisplacesNorBlocksAGenuineOne) {
  Reader<ftc_msgs::Estimate> r(4);
  auto push = [&r](int sender, long long k, double xhat) {
    r.Inject(ToMsg(sender, k, LeaderEstimate{xhat, 0.0}, 0), 100 * k);
  };
  RealtimeInput<ftc_msgs::Estimate> in(&r, "ftc/est/2", 2);
  // A forged sample of period 5 arrives after the genuine one: it must not win as the newer.
  push(2, 5, 1.0);
  push(2, 5, std::numeric_limits<double>::quiet_NaN());
  in.Take(5);
  ASSERT_TRUE(in.held.valid);
  EXPECT_EQ(in.held.sample.xhat()[0], 1.0);
  EXPECT_EQ(in.rejected, 1);
  EXPECT_TRUE(r.empty());
  // A forged sample of a far period does not make period 6 look fresh, and does not hide
  // the genuine sample of period 6 queued behind it.
  push(9, 1000000, 0.0);
  EXPECT_FALSE(in.Fresh(6));
  push(2, 6, 2.0);
  EXPECT_TRUE(in.Fresh(6));
  in.Take(6);
  EXPECT_EQ(in.held.sample.step(), 6);
  EXPECT_EQ(in.previous.sample.step(), 5);
  EXPECT_EQ(r.size(), 1u);
}

// The queue is a ring: a full one drops its oldest sample (counted), keeps the order, and
// RemoveIf keeps the survivors in order; the source time travels with its sample.
TEST(Ring, DropsTheOldestWhenFullAndKeepsOrder) {
  Reader<ftc_msgs::Estimate> r(3);
  for (long long k = 0; k < 5; ++k) r.Inject(ToMsg(1, k, LeaderEstimate{0.0, 0.0}, 0), 10 * k);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.dropped(), 2u);
  for (std::size_t n = 0; n < 3; ++n) {
    EXPECT_EQ(r[n].sample.step(), static_cast<long long>(n) + 2);
    EXPECT_EQ(r[n].source_ns, 10 * (static_cast<long long>(n) + 2));
  }
  r.RemoveIf([](const Received<ftc_msgs::Estimate>& m) { return m.sample.step() == 3; });
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].sample.step(), 2);
  EXPECT_EQ(r[1].sample.step(), 4);
  EXPECT_EQ(r[1].source_ns, 40);
  r.Inject(ToMsg(1, 7, LeaderEstimate{0.0, 0.0}, 0), 70);  // wraps around the storage
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(r[2].sample.step(), 7);
  EXPECT_EQ(r.dropped(), 2u);
}

// A reader of another run's partition never matches, while a reader of the writer's own
// partition, created with it, does: the control shows discovery had every chance to match the
// other one (a slow discovery alone would otherwise pass this test), and a sample written
// after both readers exist reaches the same-partition reader only.
// Every process's participant starts from the same unicast port and takes the next free one,
// so on a machine with a hundred participants in a domain the last ones try a hundred ports and
// more. Here 300 ports of the domain are taken first (as by 150 other processes): the two
// participants must still find ports and match. With Fast DDS's default of 100 tries
// (kPortMutationTries) they found none, which was why the last-started followers of a
// 100-follower run matched nobody.
TEST(Bus, ParticipantsFindAPortBeyondAHundredTakenOnes) {
  BusOptions o = Options("bus-ports");
  o.max_participants = 200;  // unicast discovery probes the ports of participants 0..199
  std::vector<int> taken;
  for (int port = 7400 + 250 * o.domain + 10; port < 7400 + 250 * o.domain + 310; ++port) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd >= 0 && ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) {
      taken.push_back(fd);
    } else if (fd >= 0) {
      ::close(fd);  // this program's own participants hold a few of them
    }
  }
  ASSERT_GT(taken.size(), 250U);
  {
    Bus a(o);
    Bus b(o);
    auto w = a.MakeWriter<ftc_msgs::Estimate>("t/ports", Qos::kLockstep);
    auto r = b.MakeReader<ftc_msgs::Estimate>("t/ports", Qos::kLockstep);
    EXPECT_TRUE(WaitMatched(*w, *r));
    b.Shutdown();
    a.Shutdown();
  }
  for (int fd : taken) ::close(fd);
}

TEST(Bus, PartitionsIsolateRuns) {
  Bus a(Options("run-A"));
  Bus b(Options("run-B"));
  Bus c(Options("run-A"));
  auto w = a.MakeWriter<ftc_msgs::Control>("t/control", Qos::kLockstep);
  auto other = b.MakeReader<ftc_msgs::Control>("t/control", Qos::kLockstep);
  auto same = c.MakeReader<ftc_msgs::Control>("t/control", Qos::kLockstep);
  for (int i = 0; i < 200 && same->Matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(same->Matched(), 1) << "the control reader never matched: discovery failed, the test proves nothing";
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the third participant was announced with it
  ASSERT_TRUE(w->Write(ToControlMsg(1, 0, 2.0, WallClockNs())));
  EXPECT_TRUE(c.WaitUntil(Clock::now() + std::chrono::seconds(5), [&] { return !same->empty(); }));
  EXPECT_FALSE(b.WaitUntil(Clock::now() + std::chrono::milliseconds(500), [&] { return !other->empty(); }));
  EXPECT_EQ(w->Matched(), 1);  // the same-partition reader only
  EXPECT_EQ(other->Matched(), 0);
  c.Shutdown();
  b.Shutdown();
  a.Shutdown();
}

TEST(Bus, KeyedStatusHoldsMoreThanTenAgents) {
  Bus a(Options("bus-status"));
  Bus b(Options("bus-status"));
  constexpr int kAgents = 25;
  auto w = a.MakeWriter<ftc_msgs::AgentStatus>("t/status", Qos::kStatus, kAgents);
  auto r = b.MakeReader<ftc_msgs::AgentStatus>("t/status", Qos::kStatus, kAgents);
  for (int i = 0; i < 200 && (w->Matched() < 1 || r->Matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(r->Matched(), 1);
  for (int agent = 0; agent < kAgents; ++agent) {
    ftc_msgs::AgentStatus s;
    s.agent(static_cast<std::uint32_t>(agent));
    s.state(1);
    ASSERT_TRUE(w->Write(s)) << agent;
  }
  b.WaitUntil(Clock::now() + std::chrono::seconds(10), [&] { return r->size() >= kAgents; });
  std::set<unsigned> seen;
  auto lock = b.Lock();
  for (std::size_t n = 0; n < r->size(); ++n) seen.insert((*r)[n].sample.agent());
  lock.unlock();
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(kAgents));
  b.Shutdown();
  a.Shutdown();
}

// A participant holds the ports DomainPortsFree probes (so the port formula is Fast DDS's), and
// FreeDomain steps over a domain whose ports are taken.
TEST(Bus, FreeDomainStepsOverADomainInUse) {
  BusOptions o = Options("free-domain");
  o.domain = 150 + static_cast<int>(::getpid() % 30);
  {
    Bus bus(o);
    // Fast DDS numbers the participants of a process 0, 1, 2, ... (the earlier tests' count).
    EXPECT_FALSE(DomainPortsFree(o.domain, 64));
    bus.Shutdown();
  }
  const int d = o.domain + 1;
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(7400 + 250 * d + 10 + 2 * 3));  // participant 3's
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  EXPECT_TRUE(DomainPortsFree(d, 3));  // participants 0..2 only
  EXPECT_FALSE(DomainPortsFree(d, 8));
  EXPECT_NE(FreeDomain(d, 8), d);
  ::close(fd);
  EXPECT_TRUE(DomainPortsFree(d, 8));
}

}  // namespace
}  // namespace ftc::bus

namespace ftc::bus {
namespace {

// The writer table (what READY carries and START hands out) lists every writer by its GUID.
TEST(Bus, WritersListsEveryWriterById) {
  Bus a(Options("guid-pid"));
  auto w = a.MakeWriter<ftc_msgs::Control>("t/guid", Qos::kLockstep);
  const WriterTable t = a.Writers();
  ASSERT_EQ(t.count("t/guid"), 1u);
  EXPECT_EQ(t.at("t/guid"), w->Id());
  a.Shutdown();
}

TEST(WriterTable, RoundTripsAndRejectsMalformedText) {
  WriterId id{};
  for (std::size_t i = 0; i < id.size(); ++i) id[i] = static_cast<std::uint8_t>(17 * i);
  EXPECT_EQ(ToHex(id), "00112233445566778899aabb.ccddeeff");
  EXPECT_EQ(ParseWriterId(ToHex(id)), id);
  const WriterTable t = {{"ftc/est/1", id}, {"ftc/plant/1", WriterId{}}};
  EXPECT_EQ(ParseWriterTable(FormatWriterTable(t)), t);
  EXPECT_EQ(ParseWriterTable(""), WriterTable{});
  for (const char* bad : {"ftc/est/1", "=00112233445566778899aabb.ccddeeff", "ftc/est/1=0011",
                          "t=00112233445566778899aabbXccddeeff", "t=00112233445566778899aabb.ccddeefg"})
    EXPECT_FALSE(ParseWriterTable(bad).has_value()) << bad;
}

// Once a reader knows its topic's writer, queued samples of any other writer go (counted), and
// later ones never take a slot: a flood of foreign samples leaves the run's sample in place.
TEST(Reader, ForeignWritersSamplesAreDroppedAndCounted) {
  WriterId run{};
  run[0] = 1;
  WriterId intruder{};
  intruder[0] = 2;
  Reader<ftc_msgs::Estimate> r(4);
  r.Inject(ToMsg(2, 0, LeaderEstimate{0.0, 0.0}, 0), 0, intruder);  // before START: queued
  r.Inject(ToMsg(2, 0, LeaderEstimate{1.0, 0.0}, 0), 0, run);
  EXPECT_EQ(r.size(), 2u);
  r.ExpectWriter(run);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r.front().sample.xhat()[0], 1.0);
  for (int i = 0; i < 1000; ++i) r.Inject(ToMsg(2, 1, LeaderEstimate{9.0, 0.0}, 0), 0, intruder);
  EXPECT_EQ(r.size(), 1u);
  EXPECT_EQ(r.dropped(), 0u);
  EXPECT_EQ(r.foreign(), 1001u);
  EXPECT_EQ(r.first_foreign(), intruder);
}

}  // namespace
}  // namespace ftc::bus
