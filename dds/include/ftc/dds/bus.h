#pragma once
// The one DDS adapter layer: a participant with the run's transport, and typed writers and
// readers whose QoS is chosen here, deliberately, for every topic of ftc (docs/dds.md).
//
// Threading contract (what the code does; bus_test.cc tests each point):
//  - Fast DDS calls a reader's listener on its own receive thread. The listener deserializes
//    into a sample buffer of the reader's own (touched by that thread only), then, under the bus
//    mutex, copies it into the reader's private queue of {sample, source time}: a ring of fixed
//    capacity allocated when the reader is made, so a delivery allocates nothing once each slot
//    has held a sample (ftc's IDL types are fixed-size but for AgentStatus.message).
//  - Everything shared between those threads and the process's own is the readers' queues and
//    the list of waiting predicates, all under the one bus mutex. A queue is read and changed
//    only with the mutex held: inside a Bus::WaitUntil predicate (read only) or under Bus::Lock().
//  - A WaitUntil predicate only reads: the delivering thread evaluates it too, under the mutex,
//    to decide whether to wake the waiter, so it must not change anything, nor allocate. Taking
//    samples happens after WaitUntil returns, under Bus::Lock().
//  - DDS's threads only hand over: a delivery queues the sample, runs the reader's arrival
//    note (ReaderBase::SetArrivalNote, else the bus's, Bus::SetArrivalNote) and evaluates the
//    waiting threads' predicates, all under the mutex, and wakes a waiter whose predicate now
//    holds. No period, record or write runs on a DDS thread: every agent steps on its own
//    thread (LockstepDriver, node.h; the real-time loops). A note only notes (the plant's
//    notes which agent's control came): it must not block, allocate or take a lock.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ftc/link_model.h"
#include "ftc/modes.h"
#include "ftc_msgsPubSubTypes.h"

namespace ftc::bus {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

/// How a participant reaches its peers.
struct BusOptions {
  int domain = 0;
  std::string partition = "ftc";  ///< the run id: two runs never exchange samples
  /// kLoopback: UDPv4 on 127.0.0.1 only, unicast discovery to 127.0.0.1 (default, tests).
  /// kMulticast: Fast DDS's default discovery on the interfaces in `interfaces` (or all).
  /// kPeers: unicast discovery to `initial_peers`, no multicast.
  /// kServer: a Fast DDS Discovery Server client of `discovery_server` (ADDR:PORT).
  /// kAuto is `ftc run`'s request only; a bus refuses it.
  Discovery discovery = Discovery::kLoopback;
  std::vector<std::string> interfaces;     ///< UDP whitelist; empty = every interface
  std::vector<std::string> initial_peers;  ///< ADDR or ADDR:PORT
  std::string discovery_server;
  /// kUdp: UDPv4 only (the default). kShm: Fast DDS's shared-memory transport carries the
  /// data between the processes of this machine, beside UDP on 127.0.0.1 for discovery and for
  /// peers without shared memory; needs kLoopback or kServer discovery. Its segments live in
  /// /dev/shm; RemoveDeadShmFiles (shm_files.h) removes those of killed processes. kAuto is
  /// `ftc run`'s request only; a bus refuses it.
  Transport transport = Transport::kUdp;
  int max_participants = 32;  ///< participants per host to probe on unicast discovery
  std::string name = "ftc";
  /// Reliable writers' heartbeat period [s], which bounds how long a lost sample waits for its
  /// repair (two heartbeats at most); 0: by discovery, kLoopbackHeartbeatS on loopback (nothing
  /// is lost there, and each heartbeat costs every writer-reader pair two datagrams and two
  /// wake-ups), kNetworkHeartbeatS elsewhere. NACK suppression is half of it (docs/dds.md).
  double heartbeat_period_s = 0.0;
  /// Benchmarks only: reliable writers keep Fast DDS's default timing (heartbeat 3 s,
  /// piggybacked heartbeats, no NACK suppression) instead of ftc's (docs/dds.md), to measure
  /// the raw DDS ring with Fast DDS's defaults ("ring fdds"). ftc's processes never set it.
  bool fastdds_default_timing = false;
  /// DDS Security (docs/security.md): a directory made by `ftc security init` holding
  /// ca.cert.pem, governance.p7s and, for this participant's `name`, NAME.cert.pem,
  /// NAME.key.pem and NAME.permissions.p7s (SecurityFiles). Empty: no security (the default).
  std::string security_dir;
  /// Datagrams lost on send as this model says (lossy_transport.h); lossless by default.
  LinkModel network;
  /// kFtc: topics ftc/..., types ftc_msgs::T, the run's partition. kRos2: ROS 2's DDS
  /// conventions (DdsTopicName, DdsTypeName) and no partition, so that ROS 2 tools see the run.
  Naming naming = Naming::kFtc;
  /// The participant says it is ftc's (user data kFtcUserData), so that `ftc run`'s "domain in
  /// use" check counts ftc's participants only, not a ROS 2 node's or another program's (tools
  /// that stand in for such a program set it false).
  bool ftc_user_data = true;
};

/// The user data of every ftc participant (BusOptions::ftc_user_data).
inline constexpr const char* kFtcUserData = "ftc";

/// The DDS topic name of ftc's topic `topic` ("ftc/leader"): itself, or under ROS 2 naming
/// "rt/ftc/leader" (ROS 2's prefix of topics that carry messages; `ros2 topic echo /ftc/leader`).
std::string DdsTopicName(const std::string& topic, Naming naming);
/// The DDS type name of ftc's IDL type `type` ("ftc_msgs::Estimate"): itself, or under ROS 2
/// naming "ftc_msgs::msg::dds_::Estimate_" (rosidl's name of the message ftc_msgs/msg/Estimate).
std::string DdsTypeName(const std::string& type, Naming naming);

/// The files a secure participant called `name` needs from a directory made by `ftc security
/// init`.
struct SecurityFileSet {
  std::string identity_ca;     ///< ca.cert.pem: signed every identity
  std::string certificate;     ///< NAME.cert.pem
  std::string private_key;     ///< NAME.key.pem
  std::string governance;      ///< governance.p7s
  std::string permissions;     ///< NAME.permissions.p7s
  std::string permissions_ca;  ///< signed the last two: permissions-ca.cert.pem if the directory
                               ///< has one (a deployment whose permissions CA is not its
                               ///< identity CA), else ca.cert.pem
  [[nodiscard]] std::vector<std::string> All() const {
    return {identity_ca, certificate, private_key, governance, permissions, permissions_ca};
  }
};
SecurityFileSet SecurityFiles(const std::string& dir, const std::string& name);

constexpr double kLoopbackHeartbeatS = 0.1;
/// Each UDP socket's receive buffer [bytes] (SO_RCVBUF, capped by the kernel at
/// net.core.rmem_max). Discovery of a hundred processes is a burst at every participant's
/// metatraffic port: with the kernel's default (208 KiB) the orchestrator's port dropped
/// thousands of datagrams at N = 100, and some endpoints never matched (docs/dds.md, "Port
/// mapping and buffers").
constexpr int kUdpReceiveBufferBytes = 4 << 20;
/// Ports a participant tries for its unicast locators before it gives up on them (Fast DDS's
/// BuiltinAttributes::mutation_tries, default 100). Every process's participant starts from
/// the same port (its participant id is a per-process counter, so 0) and takes the next free
/// one: the 100th participant of a domain on one machine tries 100 ports. With the default the
/// last-started processes of a 100-follower run, one agent per process, had no unicast port
/// and matched nobody (docs/dds.md, "Port mapping and buffers").
constexpr std::uint32_t kPortMutationTries = 1000;
constexpr double kNetworkHeartbeatS = 0.02;
/// Lock-step where datagrams may be lost (LockstepResends): a process whose period has waited
/// kLockstepResendTypical times its typical period, but at least kLockstepResendS and at most
/// kLockstepResendMaxS [s], writes its last samples again (LockstepDriver; docs/dds.md, "Loss").
constexpr double kLockstepResendS = 0.0005;
constexpr double kLockstepResendMaxS = 0.005;
constexpr double kLockstepResendTypical = 4.0;
/// Each further resend while the same period waits waits twice as long as the one before, up to
/// 2^kLockstepResendDoublings times the first wait: resends that do not repair (a peer slowed by
/// decrypting every resend, a dead peer) must not feed themselves (docs/dds.md, "Loss").
constexpr int kLockstepResendDoublings = 6;

/// The wait before the next resend when `resends` were already sent in this period: `first`
/// doubled `resends` times, at most kLockstepResendDoublings times.
template <class Duration>
Duration LockstepResendWait(Duration first, long long resends) {
  return first * (1LL << std::clamp<long long>(resends, 0, kLockstepResendDoublings));
}

/// QoS classes of ftc's topics (docs/dds.md explains each choice).
enum class Qos {
  kLockstep,  ///< reliable, KEEP_LAST 32 (a writer leads by at most one period), HeartbeatPeriod()
  kRealtime,  ///< best effort, KEEP_LAST 4: a late sample is worse than none; a period uses the newest of period <= k
  kCommand,   ///< reliable, transient local, KEEP_LAST 4: late joiners still get START/STOP
  kStatus,    ///< reliable, transient local, keyed KEEP_LAST 1 per agent, instances sized for N
};

std::int64_t WallClockNs();

/// A DDS writer's identity: its 16-byte GUID (participant prefix + entity id).
using WriterId = std::array<std::uint8_t, 16>;
/// "010f78fd2f59242e00000000.00000103"-style hex (prefix.entity); ParseWriterId reads it back.
std::string ToHex(const WriterId& id);
std::optional<WriterId> ParseWriterId(const std::string& text);
/// The first 6 bytes of a secure participant's GUID prefix: DDS Security 1.1, 9.3.3 (PKI-DH)
/// makes them 47 bits of SHA-256 of the certificate's subject name behind a set top bit (Fast
/// DDS's adjust_participant_key), and authentication checks a peer's prefix against its
/// certificate, so in a secure run they name the identity (where the pid was before).
/// Throws std::runtime_error naming the file when it is no PEM certificate.
using IdentityPrefix = std::array<std::uint8_t, 6>;
IdentityPrefix IdentityGuidPrefix(const std::string& cert_pem_path);

/// The writer table of a run: for every topic, the one writer whose samples are the run's.
/// Text form (READY, START): "topic=GUID;topic=GUID;...".
using WriterTable = std::map<std::string, WriterId>;
std::string FormatWriterTable(const WriterTable& t);
/// Parses the text form; nullopt when it is malformed.
std::optional<WriterTable> ParseWriterTable(const std::string& text);

class Bus;

/// A FIFO of at most `capacity` elements over storage allocated once: pushing into a full ring
/// overwrites the oldest. Not thread-safe: a Reader guards its ring with the bus mutex.
template <typename E>
class Ring {
 public:
  explicit Ring(std::size_t capacity = 1) : slots_(std::max<std::size_t>(capacity, 1)) {}
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] std::size_t capacity() const { return slots_.size(); }
  /// The i-th oldest element, 0 <= i < size().
  const E& operator[](std::size_t i) const { return slots_[(head_ + i) % slots_.size()]; }
  const E& front() const { return (*this)[0]; }
  /// Copies e into the next slot (a copy-assignment into storage that already exists).
  /// Returns true when the ring was full and the oldest element was dropped.
  bool Push(const E& e) {
    const bool full = size_ == slots_.size();
    if (full) PopFront();
    slots_[(head_ + size_) % slots_.size()] = e;
    ++size_;
    return full;
  }
  void PopFront() {
    head_ = (head_ + 1) % slots_.size();
    --size_;
  }
  /// Removes every element for which drop(e) is true, keeping the others in order.
  template <typename Drop>
  void RemoveIf(Drop drop) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < size_; ++i) {
      E& e = slots_[(head_ + i) % slots_.size()];
      if (drop(static_cast<const E&>(e))) continue;
      if (kept != i) std::swap(slots_[(head_ + kept) % slots_.size()], e);
      ++kept;
    }
    size_ = kept;
  }

 private:
  std::vector<E> slots_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// Type-erased writer side of a topic.
class WriterBase {
 public:
  virtual ~WriterBase() = default;
  [[nodiscard]] int Matched() const;
  [[nodiscard]] WriterId Id() const;
  fdds::DataWriter* raw() const { return writer_; }
  /// From now on the writer keeps its last `depth` samples (0: none), which Resend writes again.
  virtual void KeepForResend(std::size_t depth) = 0;
  /// Writes the kept samples again, oldest first (lock-step's own repair where datagrams may be
  /// lost, LockstepResends: a reader takes a period's sample wherever it is in its queue and
  /// drops the copies, TakePeriod). Returns how many the middleware took. Not concurrently
  /// with Write.
  virtual int Resend() = 0;

 protected:
  fdds::DataWriter* writer_ = nullptr;
};

template <typename T>
class Writer : public WriterBase {
 public:
  explicit Writer(fdds::DataWriter* w) { writer_ = w; }
  /// Returns false (with the return code in *why) when the middleware refused the sample.
  bool Write(const T& sample, std::string* why = nullptr) {
    if (keep_) kept_.Push(sample);
    // Fast DDS 2.9's DataWriter::write returns bool: false on a timeout (max_blocking_time) or
    // a full history.
    if (writer_->write(const_cast<T*>(&sample))) return true;
    if (why != nullptr) *why = "the middleware refused the sample (blocked past max_blocking_time or history full)";
    return false;
  }
  void KeepForResend(std::size_t depth) override {
    keep_ = depth > 0;
    kept_ = Ring<T>(depth);
  }
  int Resend() override {
    int sent = 0;
    for (std::size_t i = 0; i < kept_.size(); ++i)  // oldest first
      if (writer_->write(const_cast<T*>(&kept_[i]))) ++sent;
    return sent;
  }

 private:
  bool keep_ = false;
  Ring<T> kept_;
};

/// A received sample, its source timestamp (ns on the sender's wall clock), its writer and
/// when it arrived (ns on this machine's wall clock, as the delivery queued it; 0: not known).
/// arrived_ns - source_ns is its transit, on one clock only where the machines' clocks agree.
template <typename T>
struct Received {
  T sample;
  std::int64_t source_ns = 0;
  WriterId writer{};
  std::int64_t arrived_ns = 0;
};

/// Reader side: samples arrive on a Fast DDS thread and wait in the reader's queue until the
/// process takes them. Every member below but Matched() needs the bus mutex held:
/// inside a Bus::WaitUntil predicate (the const ones only) or under Bus::Lock().
class ReaderBase : public fdds::DataReaderListener {
 public:
  ~ReaderBase() override;
  [[nodiscard]] int Matched() const;
  fdds::DataReader* raw() const { return reader_; }
  /// Samples overwritten because the queue was full (under the bus mutex).
  std::uint64_t dropped() const { return dropped_; }
  /// Samples dropped because their writer is not the topic's writer of the run (under the bus
  /// mutex), and the first such writer.
  std::uint64_t foreign() const { return foreign_; }
  const WriterId& first_foreign() const { return first_foreign_; }
  const std::string& topic() const { return topic_; }
  /// From now on only samples of `w` are the run's: the queued samples of any other writer
  /// are dropped now, later ones on arrival, each counted as foreign. Under the bus mutex.
  virtual void ExpectWriter(const WriterId& w) = 0;
  /// Calls *note on the delivering thread, under the bus mutex, after each sample is queued
  /// to this reader and before the waiters' predicates, instead of the bus's note (nullptr: the
  /// bus's). It only notes (see the top of this file); it must outlive Shutdown().
  void SetArrivalNote(std::function<void()>* note) { note_.store(note); }

 protected:
  friend class Bus;
  /// Whether a sample of writer w is the run's; counts it as foreign when not. Under the mutex.
  bool Admit(const WriterId& w) {
    if (!expect_ || w == expected_) return true;
    if (foreign_++ == 0) first_foreign_ = w;
    return false;
  }
  fdds::DataReader* reader_ = nullptr;
  Bus* bus_ = nullptr;
  std::string topic_;
  std::uint64_t dropped_ = 0;
  bool expect_ = false;
  WriterId expected_{};
  std::uint64_t foreign_ = 0;
  WriterId first_foreign_{};
  std::atomic<std::function<void()>*> note_{nullptr};
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus&) override;
};

template <typename T>
class Reader : public ReaderBase {
 public:
  explicit Reader(std::size_t capacity) : queue_(capacity) {}

  [[nodiscard]] bool empty() const { return queue_.empty(); }
  [[nodiscard]] std::size_t size() const { return queue_.size(); }
  [[nodiscard]] std::size_t capacity() const { return queue_.capacity(); }
  /// The i-th oldest sample received and not yet taken.
  const Received<T>& operator[](std::size_t i) const { return queue_[i]; }
  const Received<T>& front() const { return queue_.front(); }
  void PopFront() { queue_.PopFront(); }
  /// Queues a sample as a delivery would (the same writer check), without waking anyone
  /// (tests and tools).
  void Inject(const T& sample, std::int64_t source_ns, const WriterId& writer = {}, std::int64_t arrived_ns = 0) {
    Queue(Received<T>{sample, source_ns, writer, arrived_ns});
  }
  void ExpectWriter(const WriterId& w) override {
    expect_ = true;
    expected_ = w;
    queue_.RemoveIf([this](const Received<T>& m) { return !Admit(m.writer); });
  }
  /// Removes the samples for which drop(received) is true, keeping the others in order.
  template <typename Drop>
  void RemoveIf(Drop drop) {
    queue_.RemoveIf(drop);
  }
  /// Whether any queued sample satisfies pred (a read-only predicate may call it).
  template <typename Pred>
  [[nodiscard]] bool Any(Pred pred) const {
    for (std::size_t i = 0; i < queue_.size(); ++i)
      if (pred(queue_[i])) return true;
    return false;
  }

  /// A check every sample must pass before it takes a slot of the queue, beside the writer
  /// check: on the status topic, the run key's mac and sequence (StatusGate), so that a flood
  /// of forged or replayed statuses cannot push out the agents' own. It runs on the delivering
  /// thread under the bus mutex, so it must be short and never block (an HMAC of a few hundred
  /// bytes: about a microsecond). Samples already queued are checked when it is set (under the
  /// bus mutex).
  void SetAdmission(std::function<bool(const T&, const WriterId&)> admit) {
    admission_ = std::move(admit);
    queue_.RemoveIf([this](const Received<T>& m) {
      if (admission_(m.sample, m.writer)) return false;
      if (foreign_++ == 0) first_foreign_ = m.writer;
      return true;
    });
  }

  void on_data_available(fdds::DataReader* reader) override;

 private:
  /// A foreign writer's sample never takes a slot of the ring (a flood cannot push out the
  /// run's samples); a full ring drops its oldest. Under the bus mutex.
  void Queue(const Received<T>& r) {
    if (!Admit(r.writer)) return;
    if (admission_ && !admission_(r.sample, r.writer)) {
      if (foreign_++ == 0) first_foreign_ = r.writer;
      return;
    }
    if (queue_.Push(r)) ++dropped_;
  }
  std::function<bool(const T&, const WriterId&)> admission_;
  Ring<Received<T>> queue_;
  Received<T> incoming_;  ///< deserialization buffer: the delivering thread's only, outside the mutex
};

struct LossCounters;
class DelayLine;

/// One DomainParticipant with its publisher and subscriber.
class Bus {
 public:
  /// Throws std::runtime_error with the middleware's complaint when the participant cannot be created.
  explicit Bus(const BusOptions& options);
  /// Whether the XML profile chose this participant's transports and discovery, so that ftc
  /// applied neither its loopback confinement nor --interface (docs/dds.md, "XML profiles").
  [[nodiscard]] bool ProfileTransports() const { return profile_transports_; }
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  template <typename T>
  std::unique_ptr<Writer<T>> MakeWriter(const std::string& topic, Qos qos, int expected_instances = 1);
  template <typename T>
  std::unique_ptr<Reader<T>> MakeReader(const std::string& topic, Qos qos, int expected_instances = 1);

  /// Waits until pred() (called with the bus mutex held, also by delivering threads: it must
  /// only read) is true, or until the deadline.
  /// While it waits, a listener that delivers a sample evaluates pred() itself and wakes this
  /// thread only when it has become true: a context switch per wait, not one per sample
  /// (context switches are most of a lock-step period's CPU time, docs/dds.md). Each waiter has
  /// its own condition variable, so a delivery wakes only the threads it concerns: the other
  /// agents of a host (agent_host.h) sleep on.
  ///
  /// `only`: when pred() can change only with deliveries to that reader (say, run control),
  /// the others never evaluate it: an agent host's K watchers cost a delivery nothing.
  template <typename Pred>
  bool WaitUntil(std::chrono::steady_clock::time_point deadline, Pred pred, const ReaderBase* only = nullptr) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (pred()) return true;
    const std::function<bool()> waiting = std::ref(pred);
    std::condition_variable cv;
    waiting_.push_back({&waiting, &cv, only});
    const bool ok = cv.wait_until(lock, deadline, pred);
    waiting_.erase(std::find_if(waiting_.begin(), waiting_.end(), [&](const Waiter& w) { return w.cv == &cv; }));
    return ok;
  }
  std::unique_lock<std::mutex> Lock() { return std::unique_lock<std::mutex>(mutex_); }
  /// Wakes every waiter to recheck its predicate (takes the bus mutex).
  void Notify() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Waiter& w : waiting_) w.cv->notify_one();
  }
  /// Calls *note on the delivering thread after every delivery to a reader without a note of
  /// its own, under the mutex (ReaderBase::SetArrivalNote; nullptr: none). It must outlive
  /// Shutdown().
  void SetArrivalNote(std::function<void()>* note) { note_.store(note); }
  [[nodiscard]] const BusOptions& options() const { return options_; }
  /// Every writer made on this bus, by topic (tests; an agent reports its own writers with
  /// READY, NodeRuntime::MakeWriter, since agents may share a bus).
  [[nodiscard]] WriterTable Writers() const;
  /// Applies a run's writer table to these readers of this bus (one agent's: agents may share a
  /// bus) wherever it names their topic (START). Returns the topics it does not name.
  std::vector<std::string> ExpectWriters(const WriterTable& t, const std::vector<ReaderBase*>& readers);
  /// Samples these readers of this bus dropped as foreign so far, and the first of them as
  /// "GUID on topic" (empty when none). Takes the bus mutex.
  std::pair<std::uint64_t, std::string> Foreign(const std::vector<ReaderBase*>& readers);
  /// Datagrams this participant sent and those of them the network model lost ({0, 0} when
  /// lossless).
  [[nodiscard]] std::pair<std::uint64_t, std::uint64_t> NetworkLosses() const;
  /// Datagrams (per destination) the network model delayed.
  [[nodiscard]] std::uint64_t NetworkDelayed() const;
  /// Deletes every entity and the participant (idempotent). Owners of Readers call it before
  /// their readers are destroyed, so no listener outlives its object.
  void Shutdown();
  /// Remote participants discovered so far that carry ftc's user data (kFtcUserData).
  [[nodiscard]] int FtcPeers() const;

 private:
  template <typename T>
  friend class Reader;
  friend class ReaderBase;
  fdds::Topic* GetTopic(const std::string& name, const std::string& type_name);
  fdds::DataWriter* CreateWriter(const std::string& topic, const std::string& type, Qos qos, int instances);
  fdds::DataReader* CreateReader(const std::string& topic, const std::string& type, Qos qos, int instances,
                                 fdds::DataReaderListener* listener);
  void RegisterType(fdds::TopicDataType* type);

  BusOptions options_;
  /// Counts discovered participants by their user data (FtcPeers); outlives the participant.
  std::unique_ptr<fdds::DomainParticipantListener> watch_;
  std::shared_ptr<LossCounters> losses_;  ///< the lossy transport's, when options_.network loses
  bool profile_transports_ = false;       ///< the XML profile chose transports and discovery
  std::shared_ptr<DelayLine> delays_;     ///< its delay line, when options_.network delays
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::vector<fdds::Topic*> topics_;
  std::vector<fdds::DataWriter*> writers_;
  std::vector<fdds::DataReader*> readers_;
  std::vector<std::pair<std::string, WriterBase*>> writer_list_;
  /// Delivers one sample under the mutex and wakes the waiting thread if its predicate now holds.
  template <typename Push>
  void Deliver(Push push, const ReaderBase* from, std::function<void()>* reader_note);

  std::mutex mutex_;
  /// A thread in WaitUntil: its predicate and its condition variable (both on its stack, so they
  /// are only touched under the mutex, which it holds again before it leaves).
  struct Waiter {
    const std::function<bool()>* pred;
    std::condition_variable* cv;
    const ReaderBase* only;  ///< evaluated on deliveries to this reader only (nullptr: to any)
  };
  std::vector<Waiter> waiting_;
  std::atomic<std::function<void()>*> note_{nullptr};
};

/// Whether the bus's traffic stays on 127.0.0.1: loopback discovery, or every whitelisted
/// interface 127.0.0.1 (a one-machine inventory, whatever its discovery). Loopback loses no
/// lock-step datagram (a writer leads by at most 8 periods, far below the socket buffers), so
/// such a bus takes the loopback heartbeat and reliable lock-step (no resends). Measured with a Discovery
/// Server on 127.0.0.1, N = 20: 126 periods/s with the 1 ms repair heartbeat ftc had then, 647 without
/// (docs/dds.md, "Discovery at scale").
bool OnLoopback(const BusOptions& o);
/// Whether a bus with these options may lose datagrams: anywhere but on loopback, or with a
/// lossy network model.
bool MayLose(const BusOptions& o);
/// Whether lock-step data is best effort and repaired by ftc's agents (where datagrams may be
/// lost): a lock-step period waits for one lost sample, and Fast DDS's reliable repair costs a
/// periodic heartbeat on every writer even when nothing is lost (docs/dds.md, "Loss").
bool LockstepResends(const BusOptions& o);
/// The heartbeat period reliable writers of a bus with these options use [s].
double HeartbeatPeriod(const BusOptions& o);
/// The QoS of a writer of class `qos` on a bus with options `o` (instances: keyed topics): ftc's
/// settings on top of `base` (the XML profile's default writer QoS, in Bus::CreateWriter).
fdds::DataWriterQos WriterQos(Qos qos, int instances, const BusOptions& o,
                              fdds::DataWriterQos base = fdds::DATAWRITER_QOS_DEFAULT);

/// The default participant QoS of the Fast DDS XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE, or
/// DEFAULT_FASTRTPS_PROFILES.xml in the working directory), where every ftc participant starts.
/// Throws std::runtime_error when the profile file cannot be loaded.
fdds::DomainParticipantQos ProfileParticipantQos();
/// The XML profile file Fast DDS reads: $FASTRTPS_DEFAULT_PROFILES_FILE, or its default name.
std::string ProfilesFile();

/// Whether the metatraffic ports of participants 0..participants-1 of `domain` on 127.0.0.1 are
/// free (Fast DDS's default port mapping: 7400 + 250 domain + 10 + 2 id). A run already on the
/// domain holds them: a second run there discovers slowly or not at all (docs/dds.md).
bool DomainPortsFree(int domain, int participants);
/// The first domain from `preferred` on (1..232, wrapping) whose ports are free; `preferred`
/// if none is.
int FreeDomain(int preferred, int participants);

/// IDL type -> its generated PubSubType.
template <typename T>
struct TypeOf;
#define FTC_BUS_TYPE(T)                                   \
  template <>                                             \
  struct TypeOf<ftc_msgs::T> {                            \
    using PubSub = ftc_msgs::T##PubSubType;               \
    static const char* Name() { return "ftc_msgs::" #T; } \
  };
FTC_BUS_TYPE(Estimate)
FTC_BUS_TYPE(LeaderState)
FTC_BUS_TYPE(PlantState)
FTC_BUS_TYPE(Control)
FTC_BUS_TYPE(RunControl)
FTC_BUS_TYPE(AgentStatus)
FTC_BUS_TYPE(Token)
#undef FTC_BUS_TYPE

template <typename T>
std::unique_ptr<Writer<T>> Bus::MakeWriter(const std::string& topic, Qos qos, int expected_instances) {
  RegisterType(new typename TypeOf<T>::PubSub());
  auto w = std::make_unique<Writer<T>>(CreateWriter(topic, TypeOf<T>::Name(), qos, expected_instances));
  writer_list_.emplace_back(topic, w.get());
  return w;
}

template <typename T>
std::unique_ptr<Reader<T>> Bus::MakeReader(const std::string& topic, Qos qos, int expected_instances) {
  RegisterType(new typename TypeOf<T>::PubSub());
  // Real time keeps a few: a sample of the next period may arrive before this one is used, and
  // with --control-lead D (at most 6) the plant holds the controls of D + 1 periods.
  auto r = std::make_unique<Reader<T>>(qos == Qos::kRealtime ? 8 : (qos == Qos::kStatus ? 4096 : 256));
  r->bus_ = this;
  r->topic_ = topic;
  r->reader_ = CreateReader(topic, TypeOf<T>::Name(), qos, expected_instances, r.get());
  return r;
}

template <typename T>
void Reader<T>::on_data_available(fdds::DataReader* reader) {
  fdds::SampleInfo info;
  while (reader->take_next_sample(&incoming_.sample, &info) == ReturnCode::RETCODE_OK) {
    if (!info.valid_data) continue;
    incoming_.source_ns = info.source_timestamp.to_ns();
    incoming_.arrived_ns = WallClockNs();
    const auto& g = info.sample_identity.writer_guid();
    std::copy(g.guidPrefix.value, g.guidPrefix.value + 12, incoming_.writer.begin());
    std::copy(g.entityId.value, g.entityId.value + 4, incoming_.writer.begin() + 12);
    bus_->Deliver([&] { Queue(incoming_); }, this, note_.load());
  }
}

template <typename Push>
void Bus::Deliver(Push push, const ReaderBase* from, std::function<void()>* reader_note) {
  std::lock_guard<std::mutex> lock(mutex_);
  push();
  if (auto* note = reader_note != nullptr ? reader_note : note_.load()) (*note)();
  // Under the mutex: a waiter cannot leave (and take its condition variable with it) before.
  for (const Waiter& w : waiting_) {
    if ((w.only == nullptr || w.only == from) && (*w.pred)()) w.cv->notify_one();
  }
}

}  // namespace ftc::bus
