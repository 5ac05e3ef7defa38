#pragma once
// One logging setup for every ftc executable, on spdlog: the same line format everywhere,
// "[2026-12-15 11:09:15.057] [ftc-leader] [info] message", on stderr. Results (tables, the
// files written) go to stdout and are not log lines.
//
// The level: --log-level if given, else SPDLOG_LEVEL (spdlog's syntax, e.g. "debug" or
// "warn,ftc=debug"), else info. --quiet is --log-level warn, and also suppresses results.

#include <cstdio>
#include <exception>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace ftc {

/// main's last line of defence: returns body(), or 1 with the text on stderr when an exception
/// escaped it: one that the program's own handlers do not catch, such as a CLI11 construction
/// error or std::bad_alloc before the run begins. Without it that is std::terminate, a crash.
template <typename Body>
int GuardedMain(const char* program, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: unexpected error: %s\n", program, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: unexpected error (not a std::exception)\n", program);
  }
  return 1;
}

struct LogOptions {
  std::string level;  ///< trace | debug | info | warn | error | critical | off; empty: SPDLOG_LEVEL or info
  bool quiet = false;
};

/// The levels --log-level accepts.
inline constexpr const char* kLogLevels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};

/// Adds --log-level and --quiet to `app`.
void AddLogOptions(CLI::App& app, LogOptions& o);

/// Makes `program` the default logger's name, with the common pattern and a stderr sink, at
/// SPDLOG_LEVEL's level (or info). Call first in main. Returns what is wrong with SPDLOG_LEVEL
/// ("" when it is absent or valid; spdlog alone would turn an unknown level into "off").
std::string InitLogging(const std::string& program);

/// What is wrong with an SPDLOG_LEVEL value ("debug", "warn,ftc-leader=debug"), "" if nothing.
std::string CheckSpdlogLevel(const std::string& value);

/// Applies the parsed options over SPDLOG_LEVEL: --log-level wins, --quiet means warn.
void ApplyLogOptions(const LogOptions& o);

/// The level in force, as --log-level spells it ("info", ...): what ftc run hands its agents.
std::string LogLevelName();

/// printf-style lines through the default logger (a trailing newline is dropped), for the
/// orchestrator's messages, which format numbers printf's way.
enum class Level { kDebug, kInfo, kWarn, kError };
void Logf(Level level, const char* format, ...) __attribute__((format(printf, 2, 3)));

/// Whether info lines are printed (the orchestrator's progress line follows it).
bool InfoEnabled();

}  // namespace ftc
