#include "ftc/dds/run_key.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "ftc_msgs.h"

namespace ftc::bus {

namespace {

constexpr const char* kHex = "0123456789abcdef";

std::string Hex(const unsigned char* bytes, std::size_t n) {
  std::string out;
  out.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(kHex[bytes[i] >> 4U]);
    out.push_back(kHex[bytes[i] & 0xfU]);
  }
  return out;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// A double as the 16 hex digits of its IEEE-754 bits: exact, and the same in every language.
std::string Bits(double v) {
  std::uint64_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, u >>= 4U) out[static_cast<std::size_t>(i)] = kHex[u & 0xfU];
  return out;
}

}  // namespace

RunKey NewRunKey() {
  RunKey key{};
  if (RAND_bytes(key.data(), static_cast<int>(key.size())) != 1)
    throw std::runtime_error("cannot draw a run key: the system's random generator failed");
  return key;
}

std::string RunKeyHex(const RunKey& key) {
  return Hex(key.data(), key.size());
}

std::optional<RunKey> ParseRunKey(const std::string& text, std::string* why) {
  const auto first = text.find_first_not_of(" \t\r\n");
  const auto last = text.find_last_not_of(" \t\r\n");
  const std::string t = first == std::string::npos ? "" : text.substr(first, last - first + 1);
  if (t.size() != 2 * kRunKeyBytes) {
    if (why != nullptr) *why = "a run key is 64 hex digits, this has " + std::to_string(t.size()) + " characters";
    return std::nullopt;
  }
  RunKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) {
    const int hi = HexDigit(t[2 * i]);
    const int lo = HexDigit(t[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      const std::size_t at = hi < 0 ? 2 * i + 1 : 2 * i + 2;  // 1-based, as an editor counts
      if (why != nullptr) *why = "a run key is 64 hex digits, character " + std::to_string(at) + " is not one";
      return std::nullopt;
    }
    key[i] = static_cast<unsigned char>(hi * 16 + lo);
  }
  return key;
}

std::optional<RunKey> ReadRunKey(const std::string& source, std::string* why) {
  std::string line;
  if (source == "-") {
    if (!std::getline(std::cin, line)) {
      if (why != nullptr) *why = "--run-key -: stdin ended before a key was read";
      return std::nullopt;
    }
  } else {
    std::ifstream in(source);
    if (!in || !std::getline(in, line)) {
      if (why != nullptr) *why = "--run-key " + source + ": cannot read the file";
      return std::nullopt;
    }
  }
  std::string problem;
  auto key = ParseRunKey(line, &problem);
  if (!key && why != nullptr) *why = "--run-key " + source + ": " + problem;
  return key;
}

std::string Mac(const RunKey& key, const std::string& text) {
  unsigned char out[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), reinterpret_cast<const unsigned char*>(text.data()),
       text.size(), out, &len);
  return Hex(out, len);
}

bool MacMatches(const RunKey& key, const std::string& text, const std::string& mac) {
  const std::string want = Mac(key, text);
  return mac.size() == want.size() && CRYPTO_memcmp(mac.data(), want.data(), want.size()) == 0;
}

std::string CanonicalText(const ftc_msgs::AgentStatus& m) {
  std::string t = "AgentStatus\n";
  for (const std::string& field :
       {std::to_string(m.agent()), std::to_string(m.state()), std::to_string(m.step()), std::to_string(m.pid()),
        std::to_string(m.stamp_ns()), Bits(m.clock_offset_s()), m.message(), m.writers(), std::to_string(m.foreign()),
        m.foreign_from(), m.version(), std::to_string(m.seq())}) {
    t += field;
    t += '\n';
  }
  return t;
}

std::string CanonicalText(const ftc_msgs::RunControl& m) {
  std::string t = "RunControl\n";
  for (const std::string& field :
       {std::to_string(m.command()), std::to_string(m.t0_ns()), std::to_string(m.seq()), m.writers()}) {
    t += field;
    t += '\n';
  }
  return t;
}

void Sign(const RunKey& key, ftc_msgs::AgentStatus& m) {
  m.mac(Mac(key, CanonicalText(m)));
}
void Sign(const RunKey& key, ftc_msgs::RunControl& m) {
  m.mac(Mac(key, CanonicalText(m)));
}
bool Authentic(const RunKey& key, const ftc_msgs::AgentStatus& m) {
  return MacMatches(key, CanonicalText(m), m.mac());
}
bool Authentic(const RunKey& key, const ftc_msgs::RunControl& m) {
  return MacMatches(key, CanonicalText(m), m.mac());
}

}  // namespace ftc::bus
