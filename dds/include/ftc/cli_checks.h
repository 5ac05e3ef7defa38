#pragma once
// Command-line checks whose messages say what is wrong in words, for every ftc executable
// (CLI11's PositiveNumber answers "-1" and "abc" alike with the whole range of a double).

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

#include "ftc/link_spec.h"
#include "ftc/scenario_yaml.h"  // ScenarioError

namespace ftc {

/// A finite number > 0; `unit` names what it counts ("seconds").
inline CLI::Validator Positive(const std::string& unit) {
  return CLI::Validator(
      [unit](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number of " + unit;
        if (!std::isfinite(v) || v <= 0.0) return "must be a finite number of " + unit + " > 0, got " + text;
        return {};
      },
      "SECONDS>0");
}

/// A link model spec for --network (ParseLinkModel): every error of it, each naming its key.
inline CLI::Validator NetworkModel() {
  return CLI::Validator(
      [](std::string& spec) -> std::string {
        try {
          ParseLinkModel(spec);
          return "";
        } catch (const ScenarioError& e) {
          std::string all;
          // CLI11 names the flag itself: "--network: loss: ...", not "--network: --network: ...".
          const std::string prefix = "--network: ";
          for (const auto& m : e.errors())
            all += (all.empty() ? "" : "; ") + (m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m);
          return all;
        }
      },
      "SPEC");
}

/// --control-lead: "auto" or a whole number of periods in 0..6 (ControlLeadError, link_spec.h).
inline CLI::Validator ControlLeadSpec() {
  return CLI::Validator([](std::string& text) -> std::string { return ControlLeadError(text); }, "auto|0..6");
}

}  // namespace ftc
