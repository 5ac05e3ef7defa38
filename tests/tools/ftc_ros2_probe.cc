// ftc-ros2-probe: what a ROS 2 node sees of a run with --naming ros2, without ROS 2. A plain
// Fast DDS participant (not ftc's Bus) on the domain of ROS_DOMAIN_ID, with no partition, that
// subscribes to ROS 2's names only: topic "rt/ftc/leader", type "ftc_msgs::msg::dds_::LeaderState_"
// (as rosidl names the message ftc_msgs/msg/LeaderState), best effort, like `ros2 topic echo`.
// Prints "step x v" per sample, and "received N" at the end; exits 0 when it received any. Transport: UDP on 127.0.0.1
// only, unicast discovery (ftc's loopback mode), so the test's traffic stays on loopback.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "ftc_msgsPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {
rtps::Locator_t Loopback() {
  rtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(loc, "127.0.0.1");
  return loc;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ftc-ros2-probe: subscribe to rt/ftc/leader with ROS 2's names and types"};
  int count = 50;
  double timeout_s = 30.0;
  std::string topic = "rt/ftc/leader";
  std::string type_name = "ftc_msgs::msg::dds_::LeaderState_";
  double idle_s = 2.0;
  app.add_option("--count", count, "samples to receive at most");
  app.add_option("--idle", idle_s, "after the first sample, stop when none came for this long [s]");
  app.add_option("--timeout", timeout_s, "seconds to wait for them");
  app.add_option("--topic", topic, "DDS topic name");
  app.add_option("--type", type_name, "DDS type name");
  CLI11_PARSE(app, argc, argv);
  const char* env = std::getenv("ROS_DOMAIN_ID");
  const int domain = env != nullptr ? std::atoi(env) : 0;

  fdds::DomainParticipantQos qos;
  qos.name("ros2-probe");
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  udp->maxInitialPeersRange = 32;
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.push_back(udp);
  auto& builtin = qos.wire_protocol().builtin;
  builtin.initialPeersList.push_back(Loopback());
  builtin.metatrafficUnicastLocatorList.push_back(Loopback());
  builtin.metatrafficMulticastLocatorList.clear();
  qos.wire_protocol().default_unicast_locator_list.push_back(Loopback());
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* p = factory->create_participant(static_cast<fdds::DomainId_t>(domain), qos);
  if (p == nullptr) {
    std::fprintf(stderr, "ftc-ros2-probe: cannot create a participant on domain %d\n", domain);
    return 1;
  }
  auto* pubsub = new ftc_msgs::LeaderStatePubSubType();
  pubsub->setName(type_name.c_str());
  fdds::TypeSupport ts(pubsub);
  ts.register_type(p);
  fdds::Topic* t = p->create_topic(topic, type_name, fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);  // no partition, as ROS 2
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;  // matches reliable and best-effort writers
  rq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;             // keep what arrives between polls
  fdds::DataReader* r = sub->create_datareader(t, rq);
  int received = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  ftc_msgs::LeaderState s;
  fdds::SampleInfo info;
  auto last = std::chrono::steady_clock::now();
  while (received < count && std::chrono::steady_clock::now() < deadline) {
    if (r->take_next_sample(&s, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK && info.valid_data) {
      std::printf("%lld %.17g %.17g\n", static_cast<long long>(s.step()), s.x()[0], s.v()[0]);
      ++received;
      last = std::chrono::steady_clock::now();
    } else {
      if (received > 0 && std::chrono::steady_clock::now() - last > std::chrono::duration<double>(idle_s)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  std::printf("received %d\n", received);
  std::fflush(stdout);
  p->delete_contained_entities();
  factory->delete_participant(p);
  return received > 0 ? 0 : 3;
}
