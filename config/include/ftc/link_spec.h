#pragma once
// `--network SPEC`: a LinkModel from "loss=0.05,delay=20ms,jitter=10ms,seed=7" (keys: loss, a
// fraction in [0, 1) or a percentage "1%"; delay and jitter, durations "20ms", "500us" or
// seconds, jitter <= delay; seed, a non-negative integer). Every error at once, each naming its key.

#include <optional>
#include <string>

#include "ftc/link_model.h"

namespace ftc {

/// Throws ScenarioError listing every bad or unknown key of `spec`.
LinkModel ParseLinkModel(const std::string& spec);
/// The spec that ParseLinkModel reads back to the same model ("loss=0.01,seed=7[,delay=..,jitter=..]").
std::string FormatLinkModel(const LinkModel& m);

/// What is wrong with a `--control-lead` value, or "" when it is "auto" or a whole number of
/// periods in 0..realtime::kMaxControlLead (realtime_step.h).
std::string ControlLeadError(const std::string& text);
/// A `--control-lead` value: the number of periods, or nullopt for "auto". Throws ScenarioError
/// naming --control-lead (ControlLeadError).
std::optional<int> ParseControlLead(const std::string& text);
/// The control lead D [periods]: `given`, or for auto (nullopt) the smallest that covers the
/// link model's largest one-way delay, delay + jitter, at period `h` [s]
/// (realtime::AutoControlLead); 0 for auto without a model (`network` empty). Throws
/// ScenarioError naming --network (ParseLinkModel).
int ControlLeadFor(std::optional<int> given, const std::string& network, double h);

}  // namespace ftc
