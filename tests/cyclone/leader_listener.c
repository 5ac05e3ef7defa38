/* ftc-cyclone-listener: what another vendor's DDS sees of `ftc run --naming ros2`. An Eclipse
 * Cyclone DDS participant on the domain of ROS_DOMAIN_ID subscribes to topic "rt/ftc/leader"
 * with type "ftc_msgs::msg::dds_::LeaderState_" (ros2_leader.idl, from the ROS 2 message alone),
 * reliable and keeping every sample (so every period must come), no partition, as a ROS 2 node
 * would. It prints "step x v" per sample
 * (axis 1, every digit) and "received N" at the end, and exits 0 when it received any, 3 when
 * none, 1 on an error. Docs: docs/plant-contract.md, "Other DDS implementations". The test
 * gives it a configuration (CYCLONEDDS_URI) that keeps it on 127.0.0.1 with unicast discovery. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "ros2_leader.h"

static double Now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char** argv) {
  long count = 1000000;
  double timeout_s = 60.0;
  double idle_s = 2.0;
  for (int a = 1; a + 1 < argc; a += 2) {
    if (strcmp(argv[a], "--count") == 0) count = strtol(argv[a + 1], NULL, 10);
    else if (strcmp(argv[a], "--timeout") == 0) timeout_s = strtod(argv[a + 1], NULL);
    else if (strcmp(argv[a], "--idle") == 0) idle_s = strtod(argv[a + 1], NULL);
    else {
      fprintf(stderr, "ftc-cyclone-listener: unknown option %s (--count N, --timeout S, --idle S)\n", argv[a]);
      return 1;
    }
  }
  const char* env = getenv("ROS_DOMAIN_ID");
  const dds_domainid_t domain = env != NULL ? (dds_domainid_t)atoi(env) : 0;
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "ftc-cyclone-listener: cannot create a participant on domain %u: %s\n", (unsigned)domain,
            dds_strretcode(-participant));
    return 1;
  }
  const dds_entity_t topic =
      dds_create_topic(participant, &ftc_msgs_msg_dds__LeaderState__desc, "rt/ftc/leader", NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "ftc-cyclone-listener: cannot create the topic: %s\n", dds_strretcode(-topic));
    return 1;
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, "ftc-cyclone-listener: cannot create the reader: %s\n", dds_strretcode(-reader));
    return 1;
  }
  long received = 0;
  const double deadline = Now() + timeout_s;
  double last = Now();
  ftc_msgs_msg_dds__LeaderState_ sample;
  void* samples[1] = {&sample};
  dds_sample_info_t info;
  while (received < count && Now() < deadline) {
    const dds_return_t n = dds_take(reader, samples, &info, 1, 1);
    if (n > 0 && info.valid_data) {
      printf("%lld %.17g %.17g\n", (long long)sample.step, sample.x[0], sample.v[0]);
      ++received;
      last = Now();
    } else {
      if (received > 0 && Now() - last > idle_s) break;
      dds_sleepfor(DDS_MSECS(1));
    }
  }
  printf("received %ld\n", received);
  fflush(stdout);
  dds_delete(participant);
  return received > 0 ? 0 : 3;
}
