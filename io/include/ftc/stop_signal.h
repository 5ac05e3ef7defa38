#pragma once
// The one stop flag of an ftc process: SIGINT and SIGTERM set it (an atomic store, the only
// thing the handler does); loops poll it and end cleanly, keeping what they recorded.

#include <atomic>

namespace ftc {

extern std::atomic<bool> g_stop_requested;

/// Installs the SIGINT/SIGTERM handlers that set g_stop_requested.
void InstallStopHandlers();

}  // namespace ftc
