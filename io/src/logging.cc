#include "ftc/logging.h"

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>  // stderr_color_mt too
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace ftc {

namespace {
constexpr const char* kPattern = "[%Y-%m-%d %H:%M:%S.%e] [%n] [%l] %v";
}  // namespace

void AddLogOptions(CLI::App& app, LogOptions& o) {
  app.add_option("--log-level", o.level,
                 "trace | debug | info | warn | error | critical | off (default: SPDLOG_LEVEL, else info)")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kLogLevels), std::end(kLogLevels))));
  app.add_flag("--quiet", o.quiet, "warnings and errors only: no progress, no results on stdout");
}

std::string CheckSpdlogLevel(const std::string& value) {
  std::size_t at = 0;
  while (at <= value.size()) {
    std::size_t end = value.find(',', at);
    if (end == std::string::npos) end = value.size();
    std::string entry = value.substr(at, end - at);
    if (const auto eq = entry.find('='); eq != std::string::npos) entry = entry.substr(eq + 1);
    const bool known = entry == "warning" || entry == "err" ||
                       std::find(std::begin(kLogLevels), std::end(kLogLevels), entry) != std::end(kLogLevels);
    if (!known)
      return "SPDLOG_LEVEL='" + value + "': unknown level '" + entry +
             "' (trace, debug, info, warn, error, critical, off; or NAME=LEVEL, comma-separated)";
    at = end + 1;
  }
  return "";
}

std::string InitLogging(const std::string& program) {
  auto logger = spdlog::stderr_color_mt(program);
  logger->set_pattern(kPattern);
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::info);
  const char* env = std::getenv("SPDLOG_LEVEL");
  if (env == nullptr || *env == '\0') return "";
  if (std::string problem = CheckSpdlogLevel(env); !problem.empty()) return problem;
  spdlog::cfg::load_env_levels();
  return "";
}

void ApplyLogOptions(const LogOptions& o) {
  if (!o.level.empty()) {
    spdlog::set_level(spdlog::level::from_str(o.level));
  } else if (o.quiet && spdlog::default_logger()->level() < spdlog::level::warn) {
    spdlog::set_level(spdlog::level::warn);
  }
}

void Logf(Level level, const char* format, ...) {
  static constexpr spdlog::level::level_enum kLevels[] = {spdlog::level::debug, spdlog::level::info,
                                                          spdlog::level::warn, spdlog::level::err};
  const auto l = kLevels[static_cast<int>(level)];
  if (!spdlog::default_logger()->should_log(l)) return;
  char buf[2048];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  std::string_view text(buf, n < 0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(n), sizeof buf - 1));
  while (!text.empty() && text.back() == '\n') text.remove_suffix(1);
  spdlog::log(l, "{}", text);
}

bool InfoEnabled() {
  return spdlog::default_logger()->should_log(spdlog::level::info);
}

std::string LogLevelName() {
  const auto name = spdlog::level::to_string_view(spdlog::default_logger()->level());
  const std::string_view text(name.data(), name.size());
  return text == "warning" ? "warn" : std::string(text);
}

}  // namespace ftc
