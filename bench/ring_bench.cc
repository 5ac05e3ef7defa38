// Raw DDS baseline: N processes in a ring, one topic per agent, each waiting for both
// neighbours' sample of step k before publishing step k+1 (a lock-step ring), on the
// same adapter layer and QoS as lock-step. Prints steps per second.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "ftc/dds/bus.h"
#include "ftc/dds/node.h"
#include "ftc/dds/translate.h"

namespace {

int Agent(int i, int n, long long steps, int domain, const std::string& partition, bool fastdds_timing, int write_fd) {
  ftc::bus::BusOptions o;
  o.domain = domain;
  o.partition = partition;
  o.max_participants = n + 4;
  o.name = "ring-" + std::to_string(i);
  o.fastdds_default_timing = fastdds_timing;
  ftc::bus::Bus bus(o);
  const int left = (i + n - 1) % n;
  const int right = (i + 1) % n;
  auto out = bus.MakeWriter<ftc_msgs::Token>("ring/" + std::to_string(i), ftc::bus::Qos::kLockstep);
  auto in_l = bus.MakeReader<ftc_msgs::Token>("ring/" + std::to_string(left), ftc::bus::Qos::kLockstep);
  auto in_r = bus.MakeReader<ftc_msgs::Token>("ring/" + std::to_string(right), ftc::bus::Qos::kLockstep);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (out->Matched() < 2 || in_l->Matched() < 1 || in_r->Matched() < 1) {
    if (std::chrono::steady_clock::now() > give_up) return 2;
    bus.WaitUntil(std::chrono::steady_clock::now() + std::chrono::milliseconds(20), [] { return false; });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let every ring member match
  ftc_msgs::Token t;
  t.agent(static_cast<std::uint32_t>(i));
  const auto start = std::chrono::steady_clock::now();
  for (long long k = 0; k < steps; ++k) {
    t.step(k);
    t.value(static_cast<double>(k));
    out->Write(t);
    ftc_msgs::Token a;
    ftc_msgs::Token b;
    const bool ok = bus.WaitUntil(std::chrono::steady_clock::now() + std::chrono::seconds(20),
                                  [&] { return ftc::bus::HasPeriod(*in_l, k) && ftc::bus::HasPeriod(*in_r, k); });
    if (!ok) return 3;
    auto lock = bus.Lock();
    ftc::bus::TakePeriod(*in_l, k, &a);
    ftc::bus::TakePeriod(*in_r, k, &b);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rate = static_cast<double>(steps) / secs;
  (void)!::write(write_fd, &rate, sizeof rate);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // neighbours get the last sample
  bus.Shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // ftc-bench-ring N STEPS [--fastdds-timing]: the last flag keeps Fast DDS's default timing
  // of reliable writers (Fast DDS's defaults, "ring fdds") instead of ftc's (docs/dds.md).
  const int n = argc > 1 ? std::atoi(argv[1]) : 5;
  const long long steps = argc > 2 ? std::atoll(argv[2]) : 2000;
  const bool fastdds_timing = argc > 3 && std::string(argv[3]) == "--fastdds-timing";
  if (n < 3 || steps < 1 || (argc > 3 && !fastdds_timing)) {
    std::fprintf(stderr, "usage: ftc-bench-ring N>=3 STEPS>=1 [--fastdds-timing]\n");
    return 2;
  }
  const int domain = ftc::bus::FreeDomain(1 + static_cast<int>(::getpid() % 200), n + 8);
  const std::string partition = "ring-" + std::to_string(::getpid());
  int fds[2];
  if (::pipe(fds) != 0) return 1;
  std::vector<pid_t> pids;
  for (int i = 0; i < n; ++i) {
    const pid_t p = ::fork();
    if (p == 0) {
      ::close(fds[0]);
      ::_exit(Agent(i, n, steps, domain, partition, fastdds_timing, fds[1]));
    }
    pids.push_back(p);
  }
  ::close(fds[1]);
  int failed = 0;
  for (pid_t p : pids) {
    int st = 0;
    ::waitpid(p, &st, 0);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) ++failed;
  }
  double rate = 0.0;
  double slowest = 1e300;
  while (::read(fds[0], &rate, sizeof rate) == static_cast<ssize_t>(sizeof rate)) slowest = std::min(slowest, rate);
  if (failed != 0) {
    std::fprintf(stderr, "ring: %d of %d agents failed\n", failed, n);
    return 1;
  }
  std::printf("%.1f\n", slowest);
  return 0;
}
