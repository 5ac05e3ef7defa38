#pragma once
// `ftc security init DIR --scenario S [--inventory I]`: the files DDS Security needs for a
// topology (docs/security.md). A certificate authority, an identity certificate and key for
// every process (leader, follower-i, plant, orchestrator), a governance document that asks
// for authentication, access control and AES-GCM encryption of payloads, metadata and whole
// RTPS messages, and per-process permissions derived from the graph (GrantOf), all signed
// by the CA with openssl (Debian's `openssl` command, S/MIME for the XML documents).
//
// The XML documents are pure functions, tested alone; SecurityInit runs openssl.

#include <string>
#include <vector>

#include "ftc/dds/translate.h"
#include "ftc/modes.h"
#include "ftc/scenario.h"

namespace CLI {
class App;
}

namespace ftc {

/// The processes of an N-follower run that get an identity: leader, follower-1..N, plant,
/// orchestrator.
std::vector<std::string> SecurityIdentities(int n);
/// The agent number GrantOf takes for an identity (-1 for the orchestrator).
int IdentityAgent(const std::string& identity, int n);

/// What keeps the DDS Security directory `dir` from serving a run of `s`, one line each: a file
/// of an identity that cannot be read (bus::SecurityFiles, with the system's reason), and each
/// topic an identity must publish or subscribe (GrantOf, every phase of a switching graph) that
/// its signed permissions (NAME.permissions.p7s) do not name, with the remedy. Empty: none.
std::vector<std::string> SecureDirProblems(const std::string& dir, const Scenario& s, Naming naming);

/// The certificate subject as openssl -subj takes it ("/O=ftc/CN=follower-3") and as the
/// permissions name it, in RFC 2253 order ("CN=follower-3,O=ftc"), which is how Fast DDS
/// compares it with the certificate's subject.
std::string SubjectArg(const std::string& identity);
std::string SubjectRfc2253(const std::string& identity);

/// The governance document (DDS Security 1.1, 9.4.1.2) for domains 0..232: no
/// unauthenticated participant, join access control, and ENCRYPT for discovery, liveliness,
/// RTPS messages, metadata and data, with read and write access control on every topic.
std::string GovernanceXml();

/// The permissions document (9.4.1.3) of one identity: allow publishing and subscribing the
/// topics of `grant` in every partition (a run's partition is its id, unknown in advance) of
/// domains 0..232, deny everything else. Times are "YYYY-MM-DDTHH:MM:SS" (UTC).
std::string PermissionsXml(const std::string& identity, const bus::TopicGrant& grant, const std::string& not_before,
                           const std::string& not_after);

struct SecurityInitOptions {
  bool quiet = false;     ///< --quiet: print nothing on success
  std::string dir;        ///< created (mode 700); must not hold a CA already
  std::string scenario;   ///< the topology whose graph the permissions follow
  std::string inventory;  ///< optional: also a bundle per host in DIR/hosts/HOST/
  int days = 3650;        ///< validity of the certificates and permissions
  /// The DDS topic names the permissions grant: ftc's, or ROS 2's (rt/ftc/..., `ftc run --naming ros2`).
  Naming naming = Naming::kFtc;
};

/// The topics an identity may publish and subscribe (bus::GrantOf over every phase of the
/// graph), as DDS names them under `naming` (bus::DdsTopicName).
bus::TopicGrant NamedGrant(const Graph& g, int agent, Naming naming);

void AddSecurityOptions(CLI::App* app, SecurityInitOptions& o);

/// Writes DIR. Returns 0, or throws std::runtime_error naming the step (and openssl's message).
int SecurityInit(const SecurityInitOptions& o);

}  // namespace ftc
