#include "ftc/logging.h"

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>  // stderr_color_mt too
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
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

void InitLogging(const std::string& program) {
  auto logger = spdlog::stderr_color_mt(program);
  logger->set_pattern(kPattern);
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::info);
  spdlog::cfg::load_env_levels();  // SPDLOG_LEVEL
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
