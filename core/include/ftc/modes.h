#pragma once
// The choices of a run, as enums. A flag, an inventory key or a run.json field is spelled as
// text exactly once, here: parsing turns the text into the enum (ParseEnum, EnumChoice), and
// writing turns it back (EnumName). Nothing else compares a mode as a string.

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ftc/scenario.h"  // Protocol, Scheme

namespace ftc {

/// How periods are paced: in lock-step (each period when its inputs are there, byte-equal to
/// `ftc simulate`) or in real time (a clock of rate 1/h, late inputs held or missing).
enum class Mode { kLockstep, kRealtime };
/// What carries the agents' data between processes. kAuto is a request only: the run plan
/// resolves it (ResolveTransport) before any process sees it.
enum class Transport { kAuto, kUdp, kShm };
/// How participants find each other (BusOptions::discovery). kAuto is a request only
/// (ResolveDiscovery).
enum class Discovery { kAuto, kLoopback, kMulticast, kPeers, kServer };
/// Topic and type names: ftc's own, or ROS 2's conventions (BusOptions::naming).
enum class Naming { kFtc, kRos2 };
/// Who runs the plant: ftc-plant, started by ftc, or a program ftc does not start
/// (docs/plant-contract.md).
enum class PlantSource { kBuiltin, kExternal };
/// What a real-time run does when a follower's process is lost: stop, or go on without it.
enum class AgentLossPolicy { kStop, kContinue };

/// The spellings of an enum: value and text, in the order shown to users.
template <typename E>
struct EnumSpelling;

template <>
struct EnumSpelling<Mode> {
  static constexpr std::array<std::pair<Mode, std::string_view>, 2> kAll{
      {{Mode::kLockstep, "lockstep"}, {Mode::kRealtime, "realtime"}}};
};
template <>
struct EnumSpelling<Transport> {
  static constexpr std::array<std::pair<Transport, std::string_view>, 3> kAll{
      {{Transport::kAuto, "auto"}, {Transport::kUdp, "udp"}, {Transport::kShm, "shm"}}};
};
template <>
struct EnumSpelling<Discovery> {
  static constexpr std::array<std::pair<Discovery, std::string_view>, 5> kAll{{{Discovery::kAuto, "auto"},
                                                                               {Discovery::kLoopback, "loopback"},
                                                                               {Discovery::kMulticast, "multicast"},
                                                                               {Discovery::kPeers, "peers"},
                                                                               {Discovery::kServer, "server"}}};
};
template <>
struct EnumSpelling<Naming> {
  static constexpr std::array<std::pair<Naming, std::string_view>, 2> kAll{
      {{Naming::kFtc, "ftc"}, {Naming::kRos2, "ros2"}}};
};
template <>
struct EnumSpelling<PlantSource> {
  static constexpr std::array<std::pair<PlantSource, std::string_view>, 2> kAll{
      {{PlantSource::kBuiltin, "builtin"}, {PlantSource::kExternal, "external"}}};
};
template <>
struct EnumSpelling<AgentLossPolicy> {
  static constexpr std::array<std::pair<AgentLossPolicy, std::string_view>, 2> kAll{
      {{AgentLossPolicy::kStop, "stop"}, {AgentLossPolicy::kContinue, "continue"}}};
};

template <>
struct EnumSpelling<Protocol> {
  // non_autonomous: the spelling of older scenario files, accepted, never written.
  static constexpr std::array<std::pair<Protocol, std::string_view>, 3> kAll{
      {{Protocol::kAutonomous, "autonomous"},
       {Protocol::kNonAutonomous, "non-autonomous"},
       {Protocol::kNonAutonomous, "non_autonomous"}}};
};
template <>
struct EnumSpelling<Scheme> {
  static constexpr std::array<std::pair<Scheme, std::string_view>, 2> kAll{
      {{Scheme::kEuler, "euler"}, {Scheme::kImplicit, "implicit"}}};
};

/// Which protocols `ftc verify` samples.
enum class VerifyProtocols { kAutonomous, kNonAutonomous, kBoth };
template <>
struct EnumSpelling<VerifyProtocols> {
  static constexpr std::array<std::pair<VerifyProtocols, std::string_view>, 3> kAll{
      {{VerifyProtocols::kAutonomous, "autonomous"},
       {VerifyProtocols::kNonAutonomous, "non-autonomous"},
       {VerifyProtocols::kBoth, "both"}}};
};

/// The text of `e` ("realtime"): its first spelling.
template <typename E>
std::string EnumName(E e) {
  for (const auto& [value, text] : EnumSpelling<E>::kAll)
    if (value == e) return std::string(text);
  return "?";
}

/// The value spelled `text`; nullopt when no value is.
template <typename E>
std::optional<E> ParseEnum(std::string_view text) {
  for (const auto& [value, spelled] : EnumSpelling<E>::kAll)
    if (spelled == text) return value;
  return std::nullopt;
}

/// The spellings joined by `sep` ("lockstep | realtime"), each value's first, skipping those
/// in `except` (the kAuto of an agent's flag, which only `ftc run` resolves).
template <typename E>
std::string EnumChoices(std::string_view sep = " | ", const std::vector<E>& except = {}) {
  std::string out;
  std::vector<E> shown = except;
  for (const auto& [value, text] : EnumSpelling<E>::kAll) {
    if (std::find(shown.begin(), shown.end(), value) != shown.end()) continue;
    shown.push_back(value);
    if (!out.empty()) out += sep;
    out += text;
  }
  return out;
}

}  // namespace ftc
