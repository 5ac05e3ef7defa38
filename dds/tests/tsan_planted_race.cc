// The ThreadSanitizer gate's own check (scripts/tsan.sh): a data race planted on purpose on a
// Fast DDS delivery thread, the path every lock-step period runs on. The delivery hook and the
// main thread both increment a plain int without a lock. TSan must report it, with the hook's
// frame (PlantedRaceOnDeliveryThread) above Fast DDS's frames: a suppression that hid races
// under libfastrtps would hide this one. Built only with FTC_SANITIZE=thread; never run
// without TSan (a data race is undefined behaviour).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <thread>

#include "ftc/dds/bus.h"
#include "ftc/dds/translate.h"

namespace {
int g_unguarded = 0;  // the planted race: written by two threads, no lock, no atomic

__attribute__((noinline)) void PlantedRaceOnDeliveryThread() {
  ++g_unguarded;
}
}  // namespace

int main() {
  using namespace ftc::bus;
  BusOptions o;
  o.domain = 1 + static_cast<int>(::getpid() % 200);
  o.domain = FreeDomain(o.domain, 4);
  o.partition = "tsan-planted-race";
  Bus a(o);
  Bus b(o);
  auto w = a.MakeWriter<ftc_msgs::Estimate>("t/planted", Qos::kLockstep);
  auto r = b.MakeReader<ftc_msgs::Estimate>("t/planted", Qos::kLockstep);
  std::function<void()> hook = [] { PlantedRaceOnDeliveryThread(); };
  b.SetDeliveryHook(&hook);
  for (int i = 0; i < 200 && (w->Matched() < 1 || r->Matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (r->Matched() < 1) {
    std::fprintf(stderr, "planted race: the reader never matched\n");
    return 2;
  }
  for (long long k = 0; k < 50; ++k) {
    (void)w->Write(ToMsg(1, k, ftc::LeaderEstimate{0.0, 0.0}, WallClockNs()));
    ++g_unguarded;  // the main thread's side of the race
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const bool got = b.WaitUntil(std::chrono::steady_clock::now() + std::chrono::seconds(10), [&] { return r->size() >= 50; });
  b.Shutdown();
  a.Shutdown();
  std::printf("planted race: %s\n", got ? "50 samples delivered" : "samples missing");
  return got ? 0 : 2;
}
