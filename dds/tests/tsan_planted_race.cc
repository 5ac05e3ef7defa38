// The ThreadSanitizer gate's own check (scripts/tsan.sh): a data race planted on purpose on a
// Fast DDS delivery thread, where every sample is queued and every arrival note runs (bus.h).
// The arrival note and a thread of ours both increment a plain int without a common lock.
// TSan must report it, with the note's
// frame (PlantedRaceOnDeliveryThread) above Fast DDS's frames: a suppression that hid races
// under libfastrtps would hide this one. Built only with FTC_SANITIZE=thread; never run
// without TSan (a data race is undefined behaviour).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <thread>

#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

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
  // Both participants are in this process: without this, Fast DDS hands a sample to the
  // reader inside write(), on the writer's thread, and nothing runs on a delivery thread.
  // ftc's agents are separate processes, whose samples always come on a receive thread.
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  BusOptions o;
  o.domain = 1 + static_cast<int>(::getpid() % 200);
  o.domain = FreeDomain(o.domain, 4);
  o.partition = "tsan-planted-race";
  Bus a(o);
  Bus b(o);
  auto w = a.MakeWriter<ftc_msgs::Estimate>("t/planted", Qos::kLockstep);
  auto r = b.MakeReader<ftc_msgs::Estimate>("t/planted", Qos::kLockstep);
  std::function<void()> hook = [] { PlantedRaceOnDeliveryThread(); };
  b.SetArrivalNote(&hook);
  for (int i = 0; i < 200 && (w->Matched() < 1 || r->Matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (r->Matched() < 1) {
    std::fprintf(stderr, "planted race: the reader never matched\n");
    return 2;
  }
  // The other side of the race: a thread of ours that touches nothing of DDS, so no lock it
  // shares with the delivering thread orders the two.
  std::thread racer([] {
    for (int i = 0; i < 100; ++i) {
      ++g_unguarded;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  for (long long k = 0; k < 50; ++k) {
    (void)w->Write(ToMsg(1, k, ftc::LeaderEstimate{0.0, 0.0}, WallClockNs()));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  racer.join();
  const bool got =
      b.WaitUntil(std::chrono::steady_clock::now() + std::chrono::seconds(10), [&] { return r->size() >= 50; });
  b.Shutdown();
  a.Shutdown();
  std::printf("planted race: %s\n", got ? "50 samples delivered" : "samples missing");
  return got ? 0 : 2;
}
