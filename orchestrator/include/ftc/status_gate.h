#pragma once
// Which status samples are the agents' own. Anyone who reaches the DDS domain can write to
// ftc/status, and the domain and partition are no secret (any local user reads them from an
// agent's command line), so the orchestrator admits a status only when it carries a valid mac
// under the run key (ftc/dds/run_key.h), which it handed to the processes it started over a
// channel no other user can read (the child's stdin; ssh's; a 0600 file for an external
// plant). That works for a participant of any DDS implementation: nothing rests on a vendor's
// GUID layout. A status must also carry a `seq` above the agent's last admitted one (a replay
// is dropped), the pid ftc started the agent with where it knows it, and, in a secure run, come
// from a participant authenticated with the agent's certificate. Every rejected sample is
// counted, and the first is named with the reason. docs/security.md, "Run key". Pure,
// unit-tested.

#include <optional>
#include <string>
#include <vector>

#include "ftc/dds/bus.h"
#include "ftc/dds/run_key.h"

namespace ftc {

class StatusGate {
 public:
  /// launched_pids[a]: the pid ftc started agent a (0 leader .. N+1 plant) with; 0: unknown
  /// (started over ssh, or an external plant).
  /// `identities[a]`, in a secure run: agent a's identity GUID prefix (bus::IdentityGuidPrefix
  /// of its certificate): the writer of agent a's status must be a participant authenticated
  /// with a's certificate.
  StatusGate(bus::RunKey key, std::vector<long long> launched_pids, std::vector<bus::IdentityPrefix> identities = {});
  /// The pids and identities, once the processes are started (the gate admits statuses from
  /// the moment its reader exists; until then no pid is checked, the mac is).
  void SetLaunched(std::vector<long long> launched_pids, std::vector<bus::IdentityPrefix> identities);
  /// Whether status sample `m`, written by `writer`, is the agent's.
  bool Admit(const ftc_msgs::AgentStatus& m, const bus::WriterId& writer);
  [[nodiscard]] long long rejected() const { return rejected_; }
  /// The first rejected sample, "GUID claiming follower-3: <why>" (empty when none).
  [[nodiscard]] const std::string& first_rejected() const { return first_rejected_; }

 private:
  /// Why `m` is not the agent's; empty when it is.
  std::string Problem(const ftc_msgs::AgentStatus& m, const bus::WriterId& writer) const;
  bus::RunKey key_;
  std::vector<long long> launched_;
  std::vector<bus::IdentityPrefix> identities_;
  std::vector<long long> last_seq_;  ///< per agent: the seq of the last admitted status
  long long rejected_ = 0;
  std::string first_rejected_;
};

/// Text from another process, made safe to store and print: control characters become '?',
/// and it is cut at `max` bytes (with "..." appended).
std::string PrintableText(const std::string& text, std::size_t max = 500);

}  // namespace ftc
