#pragma once
// Command-line options whose value is one of an enum's spellings (modes.h): the text is parsed
// once, by CLI11, and the option's variable holds the enum.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "ftc/modes.h"

namespace ftc {

/// A CLI11 transform from an enum's spelling to its value; any other text is refused with
/// the accepted spellings ("'bogus' is not one of lockstep, realtime"). `except` are left out
/// of the accepted ones (ftc run's kAuto, which an agent never takes).
template <typename E>
CLI::Validator EnumChoice(std::vector<E> except = {}) {
  return CLI::Validator(
      [except](std::string& text) -> std::string {
        const std::optional<E> e = ParseEnum<E>(text);
        if (!e || std::find(except.begin(), except.end(), *e) != except.end())
          return "'" + text + "' is not one of " + EnumChoices<E>(", ", except);
        text = std::to_string(static_cast<int>(*e));
        return "";
      },
      EnumChoices<E>(" | ", except));
}

/// Adds `--name` whose value is one of E's spellings and sets `*value` from it.
template <typename E>
CLI::Option* AddEnumOption(CLI::App& app, const std::string& name, E& value, const std::string& help,
                           std::vector<E> except = {}) {
  return app.add_option(name, value, help)->transform(EnumChoice<E>(except));
}

/// The same for an optional choice: unset unless the flag is given.
template <typename E>
CLI::Option* AddEnumOption(CLI::App& app, const std::string& name, std::optional<E>& value, const std::string& help) {
  return app
      .add_option_function<E>(
          name, [&value](const E& e) { value = e; }, help)
      ->transform(EnumChoice<E>());
}

}  // namespace ftc
