#pragma once
// The run key: what makes a status, a READY and a START/STOP the run's own, whatever DDS
// implementation wrote it (docs/security.md, "Run key").
//
// `ftc run` draws 32 random bytes per run and hands them to every process it starts over a
// channel no other local user can read or write: the child's stdin pipe (through ssh's stdin on
// a remote host), and to an external plant in RUN_DIR/run.key (mode 0600 in a mode-0700
// directory). Each AgentStatus and RunControl then carries `mac`, the HMAC-SHA256 of the
// sample's canonical text (below) under that key, in lower-case hex. A sample without a valid
// mac is dropped and counted; it never displaces a genuine agent. Nothing here depends on the
// DDS domain, the partition or a vendor's GUID layout being secret. Replays are refused by
// sequence number: `seq` of a status, and of a run-control command, must increase per sender.

#include <array>
#include <optional>
#include <string>

namespace ftc_msgs {
class AgentStatus;
class RunControl;
}  // namespace ftc_msgs

namespace ftc::bus {

inline constexpr std::size_t kRunKeyBytes = 32;
using RunKey = std::array<unsigned char, kRunKeyBytes>;

/// 32 bytes from the system's CSPRNG (OpenSSL RAND_bytes). Throws std::runtime_error if it fails.
RunKey NewRunKey();
/// 64 lower-case hex digits.
std::string RunKeyHex(const RunKey& key);
/// Parses 64 hex digits (surrounding white space ignored); nullopt with `why` otherwise.
std::optional<RunKey> ParseRunKey(const std::string& text, std::string* why);
/// Reads the key from `source`: "-" is stdin (one line), anything else a file path.
/// nullopt with `why` naming the source and what is wrong.
std::optional<RunKey> ReadRunKey(const std::string& source, std::string* why);

/// HMAC-SHA256 of `text` under `key`, in lower-case hex (64 digits).
std::string Mac(const RunKey& key, const std::string& text);
/// Whether `mac` is Mac(key, text), compared in constant time.
bool MacMatches(const RunKey& key, const std::string& text, const std::string& mac);

/// The canonical texts (docs/plant-contract.md, "Run key"): the fields in IDL order, joined by
/// '\n', integers in decimal, doubles as the 16 hex digits of their IEEE-754 bits, strings as
/// they are; the first line names the type ("AgentStatus" or "RunControl").
std::string CanonicalText(const ftc_msgs::AgentStatus& m);
std::string CanonicalText(const ftc_msgs::RunControl& m);

/// Sets m.mac(); Authentic checks it.
void Sign(const RunKey& key, ftc_msgs::AgentStatus& m);
void Sign(const RunKey& key, ftc_msgs::RunControl& m);
bool Authentic(const RunKey& key, const ftc_msgs::AgentStatus& m);
bool Authentic(const RunKey& key, const ftc_msgs::RunControl& m);

}  // namespace ftc::bus
