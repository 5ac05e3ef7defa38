#pragma once
// Command-line checks whose messages say what is wrong in words, for every ftc executable
// (CLI11's PositiveNumber answers "-1" and "abc" alike with the whole range of a double).

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

#include "ftc/link_spec.h"
#include "ftc/realtime_step.h"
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

/// --control-lead: "auto" or a whole number of periods in 0..6 (realtime_step.h, kMaxControlLead).
inline CLI::Validator ControlLeadSpec() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text == "auto") return {};
        int d = -1;
        if (!CLI::detail::lexical_cast(text, d) || d < 0 || d > realtime::kMaxControlLead)
          return "must be auto or a whole number of periods from 0 to " + std::to_string(realtime::kMaxControlLead) +
                 ", got '" + text + "'";
        return {};
      },
      "auto|0..6");
}

/// The lead a --control-lead value asks for: `text` (ControlLeadSpec) as a number, or for
/// "auto" the smallest that covers the link model's largest delay, delay + jitter, at period h
/// (realtime::AutoControlLead); 0 for "auto" without a model (`network` empty).
inline int ControlLeadFor(const std::string& text, const std::string& network, double h) {
  if (text != "auto") return std::stoi(text);
  if (network.empty()) return 0;
  const LinkModel m = ParseLinkModel(network);
  return realtime::AutoControlLead(m.delay_s + m.jitter_s, h);
}

}  // namespace ftc
