#include "ftc/stop_signal.h"

#include <csignal>

namespace ftc {

std::atomic<bool> g_stop_requested{false};

namespace {
extern "C" void OnStopSignal(int /*sig*/) {
  g_stop_requested.store(true);
}
}  // namespace

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace ftc
