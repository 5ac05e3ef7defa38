#pragma once
// Which status samples are the agents' own. Anyone who reaches the DDS domain can write to
// ftc/status (issue: a forged FAILED once put an intruder's text into summary.json), so the
// orchestrator takes an agent's status only from one writer: the first whose GUID carries the
// process id the agent reports (Fast DDS 2.9 writes the pid's low 16 bits into every GUID
// prefix, bus.h GuidPid16) and, for processes it started itself (local, netns), the pid it
// started. That writer is then pinned: every other writer claiming the agent is rejected and
// counted. In a secure run the GUID prefix names the authenticated identity instead of the
// pid, and the gate checks that. Without DDS Security a writer that forges a GUID at the RTPS level is not caught;
// docs/dds.md says what this does and does not stop. Pure, unit-tested.

#include <optional>
#include <string>
#include <vector>

#include "ftc/dds/bus.h"

namespace ftc {

class StatusGate {
 public:
  /// launched_pids[a]: the pid ftc started agent a (0 leader .. N+1 plant) with; 0: unknown
  /// (started over ssh, where the remote pid is not known in advance).
  /// `identities[a]`, in a secure run: agent a's identity GUID prefix (bus::IdentityGuidPrefix
  /// of its certificate), which then replaces the pid check: the writer of agent a's status
  /// must be a participant authenticated with a's certificate.
  explicit StatusGate(std::vector<long long> launched_pids, std::vector<bus::IdentityPrefix> identities = {});
  /// Whether a status sample claiming `agent` and `pid`, written by `writer`, is the agent's.
  bool Admit(long long agent, long long pid, const bus::WriterId& writer);
  [[nodiscard]] long long rejected() const { return rejected_; }
  /// The first rejected sample, "GUID claiming follower-3" (empty when none).
  [[nodiscard]] const std::string& first_rejected() const { return first_rejected_; }

 private:
  std::vector<long long> launched_;
  std::vector<bus::IdentityPrefix> identities_;
  std::vector<std::optional<bus::WriterId>> pinned_;
  long long rejected_ = 0;
  std::string first_rejected_;
};

/// Text from another process, made safe to store and print: control characters become '?',
/// and it is cut at `max` bytes (with "..." appended).
std::string PrintableText(const std::string& text, std::size_t max = 500);

}  // namespace ftc
