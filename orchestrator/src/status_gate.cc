#include "ftc/status_gate.h"

#include "ftc/launch_plan.h"

#include <algorithm>

namespace ftc {

StatusGate::StatusGate(bus::RunKey key, std::vector<long long> launched_pids,
                       std::vector<bus::IdentityPrefix> identities)
    : key_(key),
      launched_(std::move(launched_pids)),
      identities_(std::move(identities)),
      last_seq_(launched_.size(), 0) {}

void StatusGate::SetLaunched(std::vector<long long> launched_pids, std::vector<bus::IdentityPrefix> identities) {
  launched_pids.resize(launched_.size(), 0);
  launched_ = std::move(launched_pids);
  identities_ = std::move(identities);
}

std::string StatusGate::Problem(const ftc_msgs::AgentStatus& m, const bus::WriterId& writer) const {
  const auto a = static_cast<std::size_t>(m.agent());
  if (a >= launched_.size()) return "no such agent";
  if (m.mac().empty()) return "no mac: not signed with the run key (a process ftc did not start, or an older build)";
  if (!bus::Authentic(key_, m)) return "its mac does not match the run key";
  if (m.seq() <= last_seq_[a]) return "a replay (seq " + std::to_string(m.seq()) + " already seen)";
  if (launched_[a] != 0 && m.pid() != launched_[a])
    return "pid " + std::to_string(m.pid()) + ", but ftc started it as pid " + std::to_string(launched_[a]);
  if (a < identities_.size() && !std::equal(identities_[a].begin(), identities_[a].end(), writer.begin()))
    return "its participant is not authenticated with the agent's certificate";
  return "";
}

bool StatusGate::Admit(const ftc_msgs::AgentStatus& m, const bus::WriterId& writer) {
  const std::string problem = Problem(m, writer);
  if (problem.empty()) {
    last_seq_[m.agent()] = m.seq();
    return true;
  }
  if (rejected_++ == 0) {
    const auto n_agents = static_cast<long long>(launched_.size());
    const long long agent = m.agent();
    first_rejected_ = bus::ToHex(writer) + " claiming " +
                      (agent < n_agents ? AgentName(static_cast<int>(agent), static_cast<int>(n_agents) - 2)
                                        : "agent " + std::to_string(agent)) +
                      ": " + problem;
  }
  return false;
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
