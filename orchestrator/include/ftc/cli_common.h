#pragma once
// Pieces shared by the `ftc` subcommands: scenario loading with command-line overrides,
// output directories, and the stop flag set by SIGINT/SIGTERM.

#include <optional>
#include <string>

#include "ftc/scenario.h"
#include "ftc/stop_signal.h"  // g_stop_requested, InstallStopHandlers

namespace ftc {

/// Exit codes of `ftc`, one meaning each (README, `ftc --help`).
constexpr int kExitOk = 0;
constexpr int kExitError = 1;    ///< an I/O or run-time error (the message names it)
constexpr int kExitInvalid = 2;  ///< an invalid scenario file or command line
constexpr int kExitPartial = 3;  ///< the run stopped early: its results are marked partial
constexpr const char* kExitCodesHelp =
    "Exit codes: 0 done; 1 error (I/O, a process that could not start, ...); 2 invalid scenario or command "
    "line; 3 the run stopped early and its results are marked partial (summary.json says why).";

/// Command-line overrides of scenario fields (each re-validated with the scenario).
struct Overrides {
  std::optional<Protocol> protocol;
  std::optional<Scheme> scheme;
  std::optional<double> dt;
  std::optional<double> period;
  std::optional<double> duration;
  std::optional<double> tolerance;
  std::optional<double> steady_from;
};

/// Loads SCENARIO (or the embedded paper example when empty), applies overrides, validates.
/// Throws ScenarioError with messages naming the field or flag.
Scenario LoadWithOverrides(const std::string& path, const Overrides& o);

/// Creates dir (and parents); default name when empty. Throws std::runtime_error.
std::string PrepareOutputDir(const std::string& dir, const std::string& mode, const Scenario& s);

/// Directory of the running executable (/proc/self/exe), to find ftc-leader and the others.
std::string ExecutableDir();

/// ftc's data directory (the report script, the scenarios): PREFIX/share/ftc beside
/// PREFIX/bin, the same layout in the build tree and in an install prefix or the .deb.
std::string DataDir();

}  // namespace ftc
