#include "ftc/status_gate.h"

#include "ftc/launch_plan.h"

#include <algorithm>

namespace ftc {

StatusGate::StatusGate(std::vector<long long> launched_pids, std::vector<bus::IdentityPrefix> identities)
    : launched_(std::move(launched_pids)), identities_(std::move(identities)), pinned_(launched_.size()) {}

bool StatusGate::Admit(long long agent, long long pid, const bus::WriterId& writer) {
  const auto n_agents = static_cast<long long>(launched_.size());
  bool ok = agent >= 0 && agent < n_agents;
  if (ok) {
    auto& pin = pinned_[static_cast<std::size_t>(agent)];
    if (pin) {
      ok = *pin == writer;
    } else {
      const auto a = static_cast<std::size_t>(agent);
      if (a < identities_.size()) {
        ok = std::equal(identities_[a].begin(), identities_[a].end(), writer.begin());
      } else {
        const long long launched = launched_[a];
        ok = bus::GuidPid16(writer) == static_cast<unsigned>(pid & 0xffff) && (launched == 0 || pid == launched);
      }
      if (ok) pin = writer;
    }
  }
  if (!ok && rejected_++ == 0) {
    first_rejected_ =
        bus::ToHex(writer) + " claiming " +
        (agent >= 0 && agent < n_agents ? AgentName(static_cast<int>(agent), static_cast<int>(n_agents) - 2)
                                        : "agent " + std::to_string(agent));
  }
  return ok;
}

std::string PrintableText(const std::string& text, std::size_t max) {
  std::string out;
  out.reserve(std::min(text.size(), max) + 3);
  for (std::size_t i = 0; i < text.size() && i < max; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    out.push_back(c < 0x20 || c == 0x7f ? '?' : static_cast<char>(c));
  }
  if (text.size() > max) out += "...";
  return out;
}

}  // namespace ftc
