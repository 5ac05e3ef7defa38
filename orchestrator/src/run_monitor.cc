#include "ftc/run_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ftc/launch_plan.h"
#include "ftc/status_gate.h"

namespace ftc {

namespace {
double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}
/// Seconds as a person reads them in a message: "3", "0.25", "3.1".
std::string InWords(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}
}  // namespace

double LivenessWindow(double rate_hz, double stall_timeout_s) {
  return std::min(stall_timeout_s, std::max(50.0 / rate_hz, 0.5));
}

RunMonitor::RunMonitor(int n, long long steps, double discovery_timeout_s, double stall_timeout_s,
                       Clock::time_point launched)
    : n_(n),
      steps_(steps),
      discovery_timeout_s_(discovery_timeout_s),
      stall_timeout_s_(stall_timeout_s),
      liveness_s_(stall_timeout_s),
      launched_(launched),
      last_change_(launched),
      agents_(static_cast<std::size_t>(n) + 2) {
  for (int a = 0; a <= n + 1; ++a) agents_[static_cast<std::size_t>(a)].name = AgentName(a, n);
}

void RunMonitor::Fail(std::string why) {
  if (failure_.empty()) failure_ = std::move(why);  // the first cause, not its consequences
}

void RunMonitor::LoseOrFail(int agent, std::string why) {
  AgentView& v = agents_[static_cast<std::size_t>(agent)];
  if (v.lost) return;
  if (!survivable_ || phase_ != Phase::kRunning || agent < 1 || agent > n_) {
    Fail(std::move(why));
    return;
  }
  std::vector<int> gone{agent};
  for (const auto& l : lost_) gone.push_back(l.agent);
  const RemainingGraph rest = Remaining(*survivable_, gone, phase_at_ ? phase_at_(std::max(0LL, v.step)) : 0);
  if (rest.followers.empty() || !rest.cut_off.empty()) {
    std::string who;
    for (int i : rest.cut_off) who += (who.empty() ? "" : ", ") + AgentName(i, n_);
    Fail(why + "; the run cannot go on without it (--on-agent-loss continue): " +
         (who.empty() ? std::string("no follower is left") : who + " would have no path to the leader"));
    return;
  }
  v.lost = true;
  lost_.push_back({agent, v.step, std::move(why)});
}

void RunMonitor::OnStatus(const StatusReport& r, Clock::time_point now) {
  if (r.agent < 0 || r.agent > n_ + 1) return;
  AgentView& v = agents_[static_cast<std::size_t>(r.agent)];
  if (v.lost) return;  // the run went on without it: a frozen process that thaws does not return
  if (r.step != v.step) last_change_ = now;
  v.state = r.state;
  v.step = r.step;
  v.pid = r.pid;
  v.message = PrintableText(r.message);  // another process's text: data, made safe to print
  v.clock_offset_s = r.clock_offset_s;
  v.foreign = r.foreign;
  v.foreign_from = PrintableText(r.foreign_from, 100);
  if (r.state == bus::AgentState::kReady) v.version = PrintableText(r.version, 100);
  v.seen = true;
  v.last_seen = now;
  if (r.state == bus::AgentState::kFailed) LoseOrFail(r.agent, v.name + " failed: " + v.message);
}

void RunMonitor::OnExit(int agent, long long pid, const std::string& how, const std::string& host) {
  if (agent < 0 || agent > n_ + 1) return;
  const AgentView& v = agents_[static_cast<std::size_t>(agent)];
  if (v.state == bus::AgentState::kDone || v.lost) return;  // it finished, then exited: as it should
  LoseOrFail(agent, v.name + " (pid " + std::to_string(pid) + (host.empty() ? "" : ", in " + host) + ") " + how +
                        " after reporting period " + std::to_string(v.step) +
                        (v.message.empty() ? "" : "; its last status: " + v.message) + "; see logs/" +
                        (host.empty() ? v.name : host) + ".log");
}

void RunMonitor::OnInterrupt() {
  Fail("interrupted (SIGINT/SIGTERM)");
}

long long RunMonitor::min_step() const {
  long long m = steps_;
  for (const auto& v : agents_) {
    if (!v.lost) m = std::min(m, v.step);
  }
  return m;
}

RunMonitor::Action RunMonitor::Tick(Clock::time_point now, bool peers_matched) {
  if (phase_ == Phase::kEnded) return Action::kEnd;
  Action a = Action::kWait;
  if (failure_.empty()) a = phase_ == Phase::kDiscovering ? Discovering(now, peers_matched) : Running(now);
  if (a == Action::kStart) return a;
  if (a == Action::kEnd || !failure_.empty()) {
    phase_ = Phase::kEnded;
    return Action::kEnd;
  }
  return Action::kWait;
}

void RunMonitor::ExpectVersion(std::string version, const std::vector<std::string>& hosts) {
  expected_version_ = std::move(version);
  for (std::size_t a = 0; a < agents_.size() && a < hosts.size(); ++a) agents_[a].host = hosts[a];
}

std::string RunMonitor::MixedVersions() const {
  if (expected_version_.empty()) return "";
  std::string differ;
  for (const auto& v : agents_) {
    if (v.version == expected_version_) continue;
    differ += (differ.empty() ? "" : ", ") + v.name + " on " + (v.host.empty() ? "this machine" : v.host) + " runs " +
              (v.version.empty() ? "a build that reports no version" : "ftc " + v.version);
  }
  if (differ.empty()) return "";
  return "mixed versions: this orchestrator is ftc " + expected_version_ + ", but " + differ +
         " (install the same build on every host)";
}

RunMonitor::Action RunMonitor::Discovering(Clock::time_point now, bool peers_matched) {
  const bool all_ready = peers_matched && std::all_of(agents_.begin(), agents_.end(), [](const AgentView& v) {
                           return v.state == bus::AgentState::kReady;
                         });
  if (all_ready) {
    if (const std::string mixed = MixedVersions(); !mixed.empty()) {
      Fail(mixed);
      return Action::kEnd;
    }
    discovery_seconds_ = Seconds(now - launched_);
    phase_ = Phase::kRunning;
    last_change_ = now;
    return Action::kStart;
  }
  // The agents time out on their own after discovery_timeout_s and say which peers they miss;
  // 5 s more lets that report arrive before the orchestrator gives its own.
  if (Seconds(now - launched_) > discovery_timeout_s_ + 5.0) {
    std::string why = "discovery did not complete within " + InWords(discovery_timeout_s_) + " s:";
    for (const auto& v : agents_) {
      if (v.state != bus::AgentState::kReady)
        why += " " + v.name + " [" + (v.seen ? v.message : "no status received") + "]";
    }
    Fail(why + " (likely causes: a blocked UDP port, another firewall rule, or a process that crashed at start)");
  }
  return Action::kWait;
}

std::string RunMonitor::WaitingBesides(const AgentView& silent) const {
  std::string waiting;  // "; follower-1: waiting for ..." for every other agent that said something
  for (const auto& v : agents_) {
    if (&v != &silent && !v.lost && !v.message.empty()) waiting += "; " + v.name + ": " + v.message;
  }
  return waiting;
}

RunMonitor::Action RunMonitor::Running(Clock::time_point now) {
  if (std::all_of(agents_.begin(), agents_.end(),
                  [](const AgentView& v) { return v.lost || v.state == bus::AgentState::kDone; }))
    return Action::kEnd;
  // Each process on its own: a running one reports at least every second (its progress, or
  // what it waits for; in real time every 0.1 s), so one silent for the liveness window is
  // frozen or dead, whatever the others do (in real time the others go on without it).
  for (std::size_t a = 0; a < agents_.size(); ++a) {
    const AgentView& v = agents_[a];
    if (v.lost || v.state == bus::AgentState::kDone || v.state == bus::AgentState::kFailed ||
        v.state == bus::AgentState::kStopped)
      continue;  // it ended, and lingers for STOP without reporting
    const double silent = Seconds(now - v.last_seen);
    const std::string heard = InWords(std::round(silent * 10.0) / 10.0) + " s";
    if (silent > liveness_s_ && process_state_ && process_state_(static_cast<int>(a)) == 'T') {
      LoseOrFail(static_cast<int>(a), v.name + " (pid " + std::to_string(v.pid) + ") is frozen: stopped (SIGSTOP), " +
                                          "no status for " + heard + " (liveness window " + InWords(liveness_s_) +
                                          " s) after period " + std::to_string(v.step));
      if (!failure_.empty()) return Action::kWait;
    } else if (silent > stall_timeout_s_) {
      LoseOrFail(static_cast<int>(a), v.name + " (pid " + std::to_string(v.pid) + ") has sent no status for " + heard +
                                          " (stall timeout " + InWords(stall_timeout_s_) + " s) after period " +
                                          std::to_string(v.step) + ": it is hung or frozen" + WaitingBesides(v));
      if (!failure_.empty()) return Action::kWait;
    }
  }
  if (Seconds(now - last_change_) > stall_timeout_s_) {
    // Waiting processes report what they wait for every second; a hung one reports nothing.
    const AgentView* quiet = &agents_[0];  // the leader is never lost
    for (const auto& v : agents_) {
      if (!v.lost && v.last_seen < quiet->last_seen) quiet = &v;
    }
    Fail("no progress for " + InWords(stall_timeout_s_) + " s: " + quiet->name + " (pid " + std::to_string(quiet->pid) +
         ") has sent no status for " + InWords(std::round(Seconds(now - quiet->last_seen) * 10.0) / 10.0) +
         " s after period " + std::to_string(quiet->step) + " and is probably hung" + WaitingBesides(*quiet));
  }
  return Action::kWait;
}

}  // namespace ftc
