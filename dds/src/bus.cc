#include "ftc/dds/bus.h"

#include "ftc/dds/lossy_transport.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/sha.h>
#include <openssl/x509.h>

#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <stdexcept>

namespace ftc::bus {

namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::Duration_t;

std::int64_t WallClockNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string ToHex(const WriterId& id) {
  static constexpr const char* kDigits = "0123456789abcdef";
  std::string out;
  out.reserve(33);
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (i == 12) out.push_back('.');
    out.push_back(kDigits[id[i] >> 4]);
    out.push_back(kDigits[id[i] & 15]);
  }
  return out;
}

std::optional<WriterId> ParseWriterId(const std::string& text) {
  if (text.size() != 33 || text[24] != '.') return std::nullopt;
  WriterId id{};
  std::size_t byte = 0;
  for (std::size_t i = 0; i < text.size(); i += 2) {
    if (i == 24) ++i;  // the dot
    auto nibble = [](char c) -> int {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      return -1;
    };
    const int hi = nibble(text[i]);
    const int lo = nibble(text[i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    id[byte++] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return id;
}

IdentityPrefix IdentityGuidPrefix(const std::string& cert_pem_path) {
  std::FILE* f = std::fopen(cert_pem_path.c_str(), "r");
  if (f == nullptr) throw std::runtime_error(cert_pem_path + ": " + std::strerror(errno));
  X509* cert = PEM_read_X509(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  if (cert == nullptr) throw std::runtime_error(cert_pem_path + ": not a PEM certificate");
  unsigned char md[SHA256_DIGEST_LENGTH];
  unsigned int length = 0;
  const int ok = X509_NAME_digest(X509_get_subject_name(cert), EVP_sha256(), md, &length);
  X509_free(cert);
  if (ok == 0 || length != SHA256_DIGEST_LENGTH) throw std::runtime_error(cert_pem_path + ": cannot hash its subject");
  IdentityPrefix p{};
  p[0] = static_cast<std::uint8_t>(0x80 | (md[0] >> 1));
  for (std::size_t i = 1; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>((md[i - 1] << 7) | (md[i] >> 1));
  return p;
}

std::string FormatWriterTable(const WriterTable& t) {
  std::string out;
  for (const auto& [topic, id] : t) out += (out.empty() ? "" : ";") + topic + "=" + ToHex(id);
  return out;
}

std::optional<WriterTable> ParseWriterTable(const std::string& text) {
  WriterTable t;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find(';', at);
    if (end == std::string::npos) end = text.size();
    const std::string entry = text.substr(at, end - at);
    const std::size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0) return std::nullopt;
    const auto id = ParseWriterId(entry.substr(eq + 1));
    if (!id) return std::nullopt;
    t[entry.substr(0, eq)] = *id;
    at = end + 1;
  }
  return t;
}

namespace {
WriterId WriterIdOf(const fdds::DataWriter* w) {
  WriterId id{};
  const auto& g = w->guid();
  std::copy(g.guidPrefix.value, g.guidPrefix.value + 12, id.begin());
  std::copy(g.entityId.value, g.entityId.value + 4, id.begin() + 12);
  return id;
}
}  // namespace

WriterId WriterBase::Id() const {
  return WriterIdOf(writer_);
}

WriterTable Bus::Writers() const {
  WriterTable t;
  for (const auto& [topic, w] : writer_list_) t[topic] = w->Id();
  return t;
}

std::vector<std::string> Bus::ExpectWriters(const WriterTable& t, const std::vector<ReaderBase*>& readers) {
  std::vector<std::string> unnamed;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto* r : readers) {
    const auto it = t.find(r->topic());
    if (it == t.end()) {
      unnamed.push_back(r->topic());
      continue;
    }
    r->ExpectWriter(it->second);
  }
  return unnamed;
}

std::pair<std::uint64_t, std::string> Bus::Foreign(const std::vector<ReaderBase*>& readers) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::uint64_t count = 0;
  std::string first;
  for (auto* r : readers) {
    if (r->foreign() > 0 && first.empty()) first = ToHex(r->first_foreign()) + " on " + r->topic();
    count += r->foreign();
  }
  return {count, first};
}

std::uint64_t Bus::NetworkDelayed() const {
  return losses_ ? losses_->delayed.load() : 0;
}

std::pair<std::uint64_t, std::uint64_t> Bus::NetworkLosses() const {
  if (!losses_) return {0, 0};
  return {losses_->sent.load(), losses_->lost.load()};
}

int WriterBase::Matched() const {
  fdds::PublicationMatchedStatus st;
  writer_->get_publication_matched_status(st);
  return st.current_count;
}

int ReaderBase::Matched() const {
  fdds::SubscriptionMatchedStatus st;
  reader_->get_subscription_matched_status(st);
  return st.current_count;
}

void ReaderBase::on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus&) {
  if (bus_ != nullptr) bus_->Notify();
}

namespace {

rtps::Locator_t ParseLocator(const std::string& text, std::uint32_t default_port) {
  rtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  std::string addr = text;
  std::uint32_t port = default_port;
  if (const auto colon = text.rfind(':'); colon != std::string::npos) {
    addr = text.substr(0, colon);
    port = static_cast<std::uint32_t>(std::stoul(text.substr(colon + 1)));
  }
  if (!rtps::IPLocator::setIPv4(loc, addr)) throw std::runtime_error("not an IPv4 address: '" + text + "'");
  loc.port = port;
  return loc;
}

/// DDS Security 1.1 builtin plugins (sections 9.3 PKI-DH, 9.4 Access-Permissions, 9.5
/// AES-GCM-GMAC), configured by participant properties as Fast DDS documents them. Each
/// file is checked here first: Fast DDS's own message for a missing file is only a log line
/// and a null participant.
void ApplySecurity(fdds::DomainParticipantQos& qos, const std::string& dir, const std::string& name) {
  const SecurityFileSet files = SecurityFiles(dir, name);
  for (const auto& f : files.All()) {
    if (::access(f.c_str(), R_OK) != 0)
      throw std::runtime_error("security: " + f + ": " + std::strerror(errno) +
                               " (make the directory with `ftc security init`)");
  }
  auto& p = qos.properties().properties();
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.";
  const std::string acl = "dds.sec.access.builtin.Access-Permissions.";
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back(pki + "identity_ca", "file://" + files.identity_ca);
  p.emplace_back(pki + "identity_certificate", "file://" + files.certificate);
  p.emplace_back(pki + "private_key", "file://" + files.private_key);
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back(acl + "permissions_ca", "file://" + files.permissions_ca);
  p.emplace_back(acl + "governance", "file://" + files.governance);
  p.emplace_back(acl + "permissions", "file://" + files.permissions);
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

SecurityFileSet SecurityFiles(const std::string& dir, const std::string& name) {
  const std::string separate = dir + "/permissions-ca.cert.pem";
  return {dir + "/ca.cert.pem",
          dir + "/" + name + ".cert.pem",
          dir + "/" + name + ".key.pem",
          dir + "/governance.p7s",
          dir + "/" + name + ".permissions.p7s",
          ::access(separate.c_str(), F_OK) == 0 ? separate : dir + "/ca.cert.pem"};
}

namespace {

/// Whether the XML profile (FASTRTPS_DEFAULT_PROFILES_FILE) chose the participant's transports:
/// ftc then leaves transports, whitelist and locators to it (docs/dds.md, "XML profiles").
bool ProfileSetsTransports(const fdds::DomainParticipantQos& qos) {
  return !qos.transport().user_transports.empty() || !qos.transport().use_builtin_transports;
}

/// Whether the profile chose a discovery protocol other than SIMPLE (a Discovery Server client,
/// say): ftc then sets no discovery locators.
bool ProfileSetsDiscovery(const fdds::DomainParticipantQos& qos) {
  return qos.wire_protocol().builtin.discovery_config.discoveryProtocol != rtps::DiscoveryProtocol_t::SIMPLE;
}

/// ftc's transport and discovery for `o.discovery` (BusOptions), on `udp`.
void ApplyDiscovery(fdds::DomainParticipantQos& qos, const BusOptions& o,
                    const std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor>& udp) {
  auto& builtin = qos.wire_protocol().builtin;
  // Fast DDS sends to a peer on one of this host's own addresses through 127.0.0.1 (its
  // localhost optimisation), e.g. a discovery server to the clients beside it: a whitelist
  // must then include loopback, or those datagrams are never received.
  std::vector<std::string> interfaces = o.interfaces;
  if (!interfaces.empty() && std::find(interfaces.begin(), interfaces.end(), "127.0.0.1") == interfaces.end())
    interfaces.push_back("127.0.0.1");
  qos.transport().use_builtin_transports = false;
  const bool shm = o.transport == Transport::kShm;
  if (o.transport == Transport::kAuto) throw std::runtime_error("transport 'auto' is resolved by ftc run, not a bus");
  if (shm && o.discovery != Discovery::kLoopback && o.discovery != Discovery::kServer)
    throw std::runtime_error(
        "transport shm reaches the processes of one machine only: it needs discovery "
        "'loopback' or 'server', not '" +
        EnumName(o.discovery) + "'");
  if (shm)
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  qos.transport().user_transports.push_back(udp);
  if (o.discovery == Discovery::kLoopback) {
    // Loopback only: nothing leaves 127.0.0.1, no multicast at all (docs/dds.md).
    udp->interfaceWhiteList = {"127.0.0.1"};
    builtin.initialPeersList.push_back(ParseLocator("127.0.0.1", 0));
    builtin.metatrafficUnicastLocatorList.push_back(ParseLocator("127.0.0.1", 0));
    builtin.metatrafficMulticastLocatorList.clear();
    // With shared memory, Fast DDS makes the data locators itself, one per transport (a segment
    // port and UDP on the whitelisted 127.0.0.1), and sends to a peer of this machine through
    // the segment.
    if (!shm) qos.wire_protocol().default_unicast_locator_list.push_back(ParseLocator("127.0.0.1", 0));
    return;
  }
  for (const auto& i : interfaces) udp->interfaceWhiteList.push_back(i);
  if (o.discovery == Discovery::kPeers) {
    if (o.initial_peers.empty()) throw std::runtime_error("discovery 'peers' needs at least one initial peer");
    for (const auto& p : o.initial_peers) builtin.initialPeersList.push_back(ParseLocator(p, 0));
    const std::string self = o.interfaces.empty() ? "0.0.0.0" : o.interfaces.front();
    builtin.metatrafficUnicastLocatorList.push_back(ParseLocator(self, 0));
    builtin.metatrafficMulticastLocatorList.clear();
  } else if (o.discovery == Discovery::kServer) {
    if (o.discovery_server.empty()) throw std::runtime_error("discovery 'server' needs the server's ADDR:PORT");
    // Fast DDS 2.9 turns a SIMPLE participant into a client of the servers named in
    // ROS_DISCOVERY_SERVER (server id 0 first).
    std::string server = o.discovery_server;
    if (server.find(':') == std::string::npos) server += ":11811";
    ::setenv("ROS_DISCOVERY_SERVER", server.c_str(), 1);
  } else if (o.discovery != Discovery::kMulticast) {
    throw std::runtime_error("discovery 'auto' is resolved by ftc run, not a bus");
  }
}

}  // namespace

std::string ProfilesFile() {
  const char* file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  return file != nullptr ? file : "DEFAULT_FASTRTPS_PROFILES.xml";
}

fdds::DomainParticipantQos ProfileParticipantQos() {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // FASTRTPS_DEFAULT_PROFILES_FILE, or DEFAULT_FASTRTPS_PROFILES.xml in the working directory:
  // its default participant profile is where every ftc participant starts.
  // Fast DDS only logs a profile file it cannot parse and goes on with its defaults: ftc loads
  // the file first, to say so and stop.
  if (const char* file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); file != nullptr && *file != '\0') {
    if (::access(file, R_OK) != 0)
      throw std::runtime_error(std::string("FASTRTPS_DEFAULT_PROFILES_FILE=") + file + ": " + std::strerror(errno));
    if (factory->load_XML_profiles_file(file) != ReturnCode::RETCODE_OK)
      throw std::runtime_error(std::string("FASTRTPS_DEFAULT_PROFILES_FILE=") + file +
                               ": not a valid Fast DDS XML profile file (the Fast DDS messages above say where)");
  }
  if (factory->load_profiles() != ReturnCode::RETCODE_OK)
    throw std::runtime_error("cannot load the Fast DDS XML profiles " + ProfilesFile() +
                             " (FASTRTPS_DEFAULT_PROFILES_FILE); see the Fast DDS messages above");
  fdds::DomainParticipantQos qos;
  factory->get_default_participant_qos(qos);
  return qos;
}

namespace {
/// Which discovered participants are ftc's: their user data is kFtcUserData. Called on Fast
/// DDS's discovery thread; it only records.
class ParticipantWatch : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant* /*participant*/,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const auto& data = info.info.m_userData.data_vec();
    const std::string tag(data.begin(), data.end());
    std::ostringstream guid;
    guid << info.info.m_guid.guidPrefix;
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Status::DISCOVERED_PARTICIPANT && tag == kFtcUserData) ftc_.insert(guid.str());
    if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT)
      ftc_.erase(guid.str());
  }
  int Count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(ftc_.size());
  }

 private:
  mutable std::mutex mutex_;
  std::set<std::string> ftc_;
};
}  // namespace

int Bus::FtcPeers() const {
  return watch_ ? static_cast<const ParticipantWatch&>(*watch_).Count() : 0;
}

Bus::Bus(const BusOptions& o) : options_(o), watch_(std::make_unique<ParticipantWatch>()) {
  // Fast DDS's defaults as the XML profile has them; ftc's own settings on top (docs/dds.md
  // lists them): the name, the lease, and, unless the profile chose them, transport and discovery.
  fdds::DomainParticipantQos qos = ProfileParticipantQos();
  qos.name(o.name);
  auto& builtin = qos.wire_protocol().builtin;
  // A dead peer is noticed after the participant lease (default 20 s): 3 s, announced every 0.5 s.
  builtin.discovery_config.leaseDuration = Duration_t(3, 0);
  builtin.mutation_tries = kPortMutationTries;
  builtin.discovery_config.leaseDuration_announcementperiod = Duration_t(0, 500000000);
  // Send buffers grow on demand rather than make a sender wait for a free one. A write can
  // deliver inside the process (intra-process delivery between agents of one host,
  // agent_host.h) and so run the reader's step, which writes in turn while the first write
  // still holds its buffer: with the fixed pool (Fast DDS's default) 25 agents of one host
  // waited on each other for ever at the first period.
  qos.allocation().send_buffers.dynamic = true;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->maxInitialPeersRange = static_cast<std::uint32_t>(o.max_participants);
  udp->receiveBufferSize = kUdpReceiveBufferBytes;
  if (ProfileSetsTransports(qos) || ProfileSetsDiscovery(qos)) {
    profile_transports_ = true;
    if (!o.network.Ideal())
      throw std::runtime_error("--network models ftc's own UDP transport, but the XML profile (" + ProfilesFile() +
                               ") sets the transports or the discovery protocol");
    if (!o.interfaces.empty() || o.discovery != Discovery::kLoopback || o.transport != Transport::kUdp)
      spdlog::warn(
          "{}: the XML profile {} chooses transports and discovery: --discovery {}, --transport {} and --interface "
          "are not applied",
          o.name, ProfilesFile(), EnumName(o.discovery), EnumName(o.transport));
  } else {
    if (o.transport == Transport::kShm && !o.network.Ideal())
      throw std::runtime_error(
          "--network models ftc's UDP transport, and shared memory would carry the data past "
          "it: use transport udp with --network");
    ApplyDiscovery(qos, o, udp);
  }
  if (!o.network.Ideal()) {
    // Every datagram of this participant goes through the lossy transport, discovery too.
    auto lossy = std::make_shared<LossyTransportDescriptor>(udp, o.network, StreamOf(o.name));
    losses_ = lossy->counters;
    if (!o.network.Delayless()) {
      lossy->delays = std::make_shared<DelayLine>();
      delays_ = lossy->delays;
    }
    for (auto& t : qos.transport().user_transports) {
      if (t == udp) t = lossy;
    }
  }
  if (!o.security_dir.empty()) ApplySecurity(qos, o.security_dir, o.name);
  if (o.ftc_user_data && qos.user_data().empty()) {
    const std::string tag = kFtcUserData;
    qos.user_data().setValue(std::vector<eprosima::fastrtps::rtps::octet>(tag.begin(), tag.end()));
  }
  // The listener hears participant discovery only (no status of any entity).
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(o.domain), qos, watch_.get(), fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(o.domain) + " (discovery '" +
                             EnumName(o.discovery) + "'" +
                             (o.security_dir.empty() ? "" : ", security " + o.security_dir) +
                             "); see the Fast DDS messages above");
  }
  spdlog::debug("{}: participant on domain {}, partition {}, transports and discovery {}", o.name, o.domain,
                o.partition,
                profile_transports_ ? "from the XML profile " + ProfilesFile() : "'" + EnumName(o.discovery) + "'");
  // ROS 2 uses no partition: a run is then told apart by its writers alone (START's table).
  fdds::PublisherQos pq = participant_->get_default_publisher_qos();
  if (o.naming != Naming::kRos2) pq.partition().push_back(o.partition.c_str());
  publisher_ = participant_->create_publisher(pq);
  fdds::SubscriberQos sq = participant_->get_default_subscriber_qos();
  if (o.naming != Naming::kRos2) sq.partition().push_back(o.partition.c_str());
  subscriber_ = participant_->create_subscriber(sq);
  if (publisher_ == nullptr || subscriber_ == nullptr)
    throw std::runtime_error("cannot create DDS publisher/subscriber");
}

Bus::~Bus() {
  Shutdown();
}

void Bus::Shutdown() {
  if (participant_ == nullptr) return;
  // The delay line holds the participant's sender resources: it stops before they go.
  if (delays_) delays_->Stop();
  for (auto* r : readers_) r->set_listener(nullptr);
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
  readers_.clear();
  writers_.clear();
  topics_.clear();
  writer_list_.clear();
}

ReaderBase::~ReaderBase() {
  // The owner must have called Bus::Shutdown(); if not, at least detach the listener.
  if (bus_ != nullptr && bus_->participant_ != nullptr && reader_ != nullptr) reader_->set_listener(nullptr);
}

std::string DdsTopicName(const std::string& topic, Naming naming) {
  return naming == Naming::kRos2 ? "rt/" + topic : topic;
}

std::string DdsTypeName(const std::string& type, Naming naming) {
  if (naming != Naming::kRos2) return type;
  const auto sep = type.rfind("::");
  if (sep == std::string::npos) return type;
  return type.substr(0, sep) + "::msg::dds_::" + type.substr(sep + 2) + "_";
}

void Bus::RegisterType(fdds::TopicDataType* type) {
  type->setName(DdsTypeName(type->getName(), options_.naming).c_str());
  fdds::TypeSupport ts(type);
  if (participant_->find_type(ts.get_type_name()).empty()) ts.register_type(participant_);
}

fdds::Topic* Bus::GetTopic(const std::string& ftc_name, const std::string& ftc_type) {
  const std::string name = DdsTopicName(ftc_name, options_.naming);
  for (auto* t : topics_) {
    if (t->get_name() == name) return t;
  }
  fdds::Topic* t =
      participant_->create_topic(name, DdsTypeName(ftc_type, options_.naming), participant_->get_default_topic_qos());
  if (t == nullptr) throw std::runtime_error("cannot create DDS topic " + name);
  topics_.push_back(t);
  return t;
}

namespace {
constexpr int kStatusDepth = 8;  ///< status samples kept per agent (ApplyCommon, Qos::kStatus)

template <typename Q>
void ApplyCommon(Q& q, Qos qos, int instances) {
  q.data_sharing().off();  // UDP only: no /dev/shm segments left behind by a killed process
  switch (qos) {
    case Qos::kLockstep:
      q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 32;
      q.resource_limits().max_samples = 64;
      q.resource_limits().max_instances = 1;
      q.resource_limits().max_samples_per_instance = 64;
      break;
    case Qos::kRealtime:
      q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
      q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 4;
      break;
    case Qos::kCommand:
      q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 4;
      break;
    case Qos::kStatus:
      q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      // 8 per agent, not 1: every writer of an agent's key shares that key's history, so with
      // depth 1 a forged status (dropped by the orchestrator's gate only once taken) could
      // replace the agent's own READY before it was taken. Agents also repeat READY every
      // second until START (node.h WaitStart).
      q.history().depth = kStatusDepth;
      // Keyed by agent: the default limit of 10 instances would silently stall N > 9.
      q.resource_limits().max_instances = instances;
      q.resource_limits().max_samples_per_instance = kStatusDepth;
      q.resource_limits().max_samples = instances * kStatusDepth;
      break;
  }
}

// ftc's timing of reliable writers (docs/dds.md).
void TuneReliableWriter(fdds::DataWriterQos& q, double heartbeat_s) {
  // Reliable repair: a heartbeat every `heartbeat_s` instead of 3 s (a lost sample waits for
  // the next heartbeat).
  q.reliable_writer_qos().times.heartbeatPeriod = Duration_t(heartbeat_s);
  q.reliability().max_blocking_time = Duration_t(1, 0);
  // No heartbeat after every sample: each one makes every reader answer with an ACKNACK,
  // which doubles the messages of a lock-step period. The periodic heartbeat repairs losses.
  q.reliable_writer_qos().disable_heartbeat_piggyback = true;
  // Every sample sent to a reliable reader restarts that reader's NACK-suppression timer, and a
  // restart of an idle timer wakes the participant's event thread: with the default duration
  // (0) that is one extra context switch per sample per reader. A window of half a heartbeat
  // keeps the timer armed across periods, so restarts are free (measured with 10 ms: ring
  // 4000 -> 5000 steps/s, lock-step 1600 -> 1900 periods/s for N = 5). A NACK of a sample
  // younger than the window is answered at the next heartbeat instead: a loss is repaired
  // within two heartbeats.
  q.reliable_writer_qos().times.nackSupressionDuration = Duration_t(heartbeat_s / 2.0);
}

}  // namespace

namespace {
// Fast DDS's default port mapping (RTPS 2.2, 9.6.1.1): PB + DG domain + d1 + PG participant.
constexpr int kPortBase = 7400;
constexpr int kDomainGain = 250;
constexpr int kParticipantGain = 2;
constexpr int kUnicastMetatrafficOffset = 10;
constexpr int kMaxDomain = 232;  // the largest domain whose ports fit in 16 bits
}  // namespace

bool DomainPortsFree(int domain, int participants) {
  for (int id = 0; id < participants; ++id) {
    const int port = kPortBase + kDomainGain * domain + kUnicastMetatrafficOffset + kParticipantGain * id;
    if (port > 65535) return false;
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return true;  // cannot tell: assume free
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool taken = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 && errno == EADDRINUSE;
    ::close(fd);
    if (taken) return false;
  }
  return true;
}

int FreeDomain(int preferred, int participants) {
  for (int i = 0; i < kMaxDomain; ++i) {
    const int d = 1 + (preferred - 1 + i + kMaxDomain) % kMaxDomain;
    if (DomainPortsFree(d, participants)) return d;
  }
  return preferred;
}

bool OnLoopback(const BusOptions& o) {
  if (o.discovery == Discovery::kLoopback) return true;
  return !o.interfaces.empty() &&
         std::all_of(o.interfaces.begin(), o.interfaces.end(), [](const std::string& i) { return i == "127.0.0.1"; });
}

double HeartbeatPeriod(const BusOptions& o) {
  if (o.heartbeat_period_s > 0.0) return o.heartbeat_period_s;
  return OnLoopback(o) ? kLoopbackHeartbeatS : kNetworkHeartbeatS;
}

bool MayLose(const BusOptions& o) {
  return !OnLoopback(o) || !o.network.Lossless();
}

// Where a datagram may be lost, lock-step's data goes best effort and the agents repair it
// themselves: a process whose period has not moved for kLockstepResendS writes its last samples
// again (LockstepDriver). Fast DDS's own repair (reliable, a 1 ms heartbeat, no positive ACKs)
// ran at 0.52 of the lossless rate with nothing lost and 0.43 / 0.17 at 1 % / 10 % loss
// (bench/loss_bench.sh), because every lock-step writer heartbeats while any sample
// of it is unacknowledged. On loopback nothing is lost, and reliable costs nothing extra.
bool LockstepResends(const BusOptions& o) {
  return !o.fastdds_default_timing && MayLose(o);
}

namespace {
void MakeBestEffortWhereResent(fdds::ReliabilityQosPolicy& r, Qos qos, const BusOptions& o) {
  if (qos == Qos::kLockstep && LockstepResends(o)) r.kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
}
}  // namespace

fdds::DataWriterQos WriterQos(Qos qos, int instances, const BusOptions& o, fdds::DataWriterQos q) {
  ApplyCommon(q, qos, instances);
  if (!o.fastdds_default_timing) {
    TuneReliableWriter(q, HeartbeatPeriod(o));
    // A lock-step NACK is answered at once (Fast DDS waits 5 ms by default): the whole run
    // waits for that sample.
    if (qos == Qos::kLockstep) q.reliable_writer_qos().times.nackResponseDelay = Duration_t(0, 0);
  }
  MakeBestEffortWhereResent(q.reliability(), qos, o);
  return q;
}

fdds::DataWriter* Bus::CreateWriter(const std::string& topic, const std::string& type, Qos qos, int instances) {
  fdds::DataWriter* w = publisher_->create_datawriter(
      GetTopic(topic, type), WriterQos(qos, instances, options_, publisher_->get_default_datawriter_qos()));
  if (w == nullptr) throw std::runtime_error("cannot create DDS writer on " + topic);
  spdlog::debug("{}: writer on {} ({})", options_.name, topic, ToHex(WriterIdOf(w)));
  writers_.push_back(w);
  return w;
}

fdds::DataReader* Bus::CreateReader(const std::string& topic, const std::string& type, Qos qos, int instances,
                                    fdds::DataReaderListener* listener) {
  fdds::DataReaderQos q = subscriber_->get_default_datareader_qos();  // the XML profile's
  ApplyCommon(q, qos, instances);
  if (qos == Qos::kLockstep || qos == Qos::kCommand) {
    // KEEP_ALL on the reliable readers: when a flood (a foreign writer's, say) fills the
    // reader's history before the listener has taken it, Fast DDS refuses new samples and the
    // run's reliable writers send them again, instead of the history dropping the oldest,
    // which a reliable writer would never resend (a lost lock-step sample stalls the run).
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  }
  if (qos == Qos::kLockstep && !options_.fastdds_default_timing) {
    // Answer a heartbeat at once (default: within 5 ms), so that a lost sample is asked for again
    // within a repair period, not a repair period plus 5 ms.
    q.reliable_reader_qos().times.heartbeatResponseDelay = Duration_t(0, 0);
  }
  MakeBestEffortWhereResent(q.reliability(), qos, options_);
  fdds::DataReader* r = subscriber_->create_datareader(GetTopic(topic, type), q, listener);
  if (r == nullptr) throw std::runtime_error("cannot create DDS reader on " + topic);
  spdlog::debug("{}: reader on {}", options_.name, topic);
  readers_.push_back(r);
  return r;
}

}  // namespace ftc::bus
