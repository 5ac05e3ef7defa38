#include "ftc/dds/agent_host.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

#include "ftc/dds/nodes.h"
#include "ftc/dds/serve_period.h"

namespace ftc::bus {

namespace {

/// "i" -> i when it is a whole number in 1..n; throws naming `item` otherwise.
int FollowerIndex(const std::string& text, const std::string& item, int n) {
  std::size_t used = 0;
  int i = 0;
  try {
    i = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || i < 1 || i > n)
    throw std::invalid_argument("'" + item + "' is not a follower of N = " + std::to_string(n) + " (an index 1.." +
                                std::to_string(n) + ", a range i-j, leader or plant)");
  return i;
}

}  // namespace

std::vector<int> ParseAgentList(const std::string& text, int n) {
  std::vector<int> agents;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw std::invalid_argument("'" + text + "': an empty item (agents are separated by commas)");
    if (item == "leader") {
      agents.push_back(0);
    } else if (item == "plant") {
      agents.push_back(n + 1);
    } else if (const std::size_t dash = item.find('-'); dash != std::string::npos) {
      const int from = FollowerIndex(item.substr(0, dash), item, n);
      const int to = FollowerIndex(item.substr(dash + 1), item, n);
      if (to < from) throw std::invalid_argument("'" + item + "': the range runs backwards");
      for (int i = from; i <= to; ++i) agents.push_back(i);
    } else {
      agents.push_back(FollowerIndex(item, item, n));
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::sort(agents.begin(), agents.end());
  if (const auto twice = std::adjacent_find(agents.begin(), agents.end()); twice != agents.end()) {
    const int a = *twice;
    throw std::invalid_argument("'" + text + "' names " +
                                (a == 0       ? std::string("the leader")
                                 : a == n + 1 ? "the plant"
                                              : "follower " + std::to_string(a)) +
                                " twice");
  }
  return agents;
}

std::string FormatAgentList(const std::vector<int>& agents, int n) {
  std::string out;
  auto add = [&out](const std::string& item) { out += (out.empty() ? "" : ",") + item; };
  for (std::size_t k = 0; k < agents.size();) {
    const int a = agents[k];
    if (a == 0 || a == n + 1) {
      add(a == 0 ? "leader" : "plant");
      ++k;
      continue;
    }
    std::size_t end = k;  // the run of consecutive followers a, a + 1, ...
    while (end + 1 < agents.size() && agents[end + 1] == agents[end] + 1 && agents[end + 1] <= n) ++end;
    add(end == k ? std::to_string(a) : std::to_string(a) + "-" + std::to_string(agents[end]));
    k = end + 1;
  }
  return out;
}

std::string HostName(const std::vector<int>& agents, int n) {
  std::string list = FormatAgentList(agents, n);
  std::replace(list.begin(), list.end(), ',', '+');
  return "agents-" + list;
}

namespace {

/// One agent of the host: its node, and how to run it and report for it.
struct Hosted {
  std::string name;
  std::shared_ptr<void> node;  ///< owns it (a FollowerNode, LeaderNode or PlantNode)
  std::function<int()> run;
  std::function<NodeRuntime&()> runtime;
};

template <typename Node>
Hosted Host(std::string name, std::shared_ptr<Node> node) {
  Node* raw = node.get();
  return {std::move(name), node, [raw] { return raw->Run(); }, [raw]() -> NodeRuntime& { return raw->runtime(); }};
}

/// Runs one agent on the calling thread; an exception is its FAILED report, not the process's end.
int RunOne(Hosted& h, bool realtime) {
  if (realtime) RaiseLoopPriority();  // each agent's loop above the DDS threads (node.h)
  try {
    return h.run();
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", h.name, e.what());
    h.runtime().Finish(AgentState::kFailed, -1, e.what(), 2.0);
    return kExitFailed;
  }
}

/// Real time: the followers of a host on one loop thread (agent_host.h), each on its own
/// schedule (its phase, realtime_step.h) as in a process of its own, each period served by
/// ServePeriod (serve_period.h): one thread's wake-ups instead of K threads competing for the cores. Returns
/// each one's exit code.
std::vector<int> RunFollowersRealtime(const std::vector<FollowerNode*>& followers, long long steps, Bus& bus) {
  std::vector<int> codes(followers.size(), kExitDone);
  std::vector<bool> running(followers.size(), true);
  auto end = [&](std::size_t f, int code) {
    codes[f] = code;
    running[f] = false;
  };
  // Every READY first, then START: the orchestrator sends START once every agent is READY.
  for (std::size_t f = 0; f < followers.size(); ++f) {
    if (auto code = followers[f]->Match()) end(f, *code);
  }
  for (std::size_t f = 0; f < followers.size(); ++f) {
    if (running[f]) {
      if (auto code = followers[f]->AwaitStart()) end(f, *code);
    }
  }
  for (std::size_t f = 0; f < followers.size(); ++f) {
    if (running[f]) followers[f]->RealtimeBegin();
  }
  for (long long k = 0; k <= steps; ++k) {
    std::vector<std::size_t> pending;
    for (std::size_t f = 0; f < followers.size(); ++f) {
      if (running[f]) pending.push_back(f);
    }
    ServePeriod(followers, pending, k, bus, [&](std::size_t f, int code) { end(f, code); });
  }
  // Every DONE first, then the wait for STOP (once: it reaches every follower's reader).
  bool any = false;
  for (std::size_t f = 0; f < followers.size(); ++f) {
    if (running[f]) {
      codes[f] = followers[f]->RealtimeEnd(0.0);
      any = true;
    }
  }
  if (any) followers.front()->runtime().Linger(10.0);
  return codes;
}

}  // namespace

int RunAgentHost(const NodeOptions& o, const Scenario& s, const std::vector<int>& agents) {
  if (!o.bus.security_dir.empty())
    throw std::runtime_error(
        "an agent host cannot run a secure run: DDS Security gives each agent an identity of its own, and a host has "
        "one participant (run one agent per process with --secure)");
  const int n = s.n();
  const bool realtime = o.mode == Mode::kRealtime;
  SharedBus shared;
  if (realtime) shared.scheduling = RequestRealtimePriority(o.realtime_priority);
  BusOptions bo = o.bus;
  bo.name = HostName(agents, n);
  shared.bus = std::make_shared<Bus>(bo);
  std::vector<Hosted> hosted;
  std::vector<std::shared_ptr<FollowerNode>> followers;  // real time: stepped on one thread
  int code = kExitDone;
  auto worse = [&code](int c) {
    if (c == kExitFailed || c == 1 || (c == kExitStopped && code == kExitDone)) code = c == 1 ? kExitFailed : c;
  };
  try {
    for (int a : agents) {
      if (a == 0) {
        hosted.push_back(Host("leader", std::make_shared<LeaderNode>(o, s, &shared)));
      } else if (a == n + 1) {
        hosted.push_back(Host("plant", std::make_shared<PlantNode>(o, s, &shared)));
      } else if (realtime) {
        followers.push_back(std::make_shared<FollowerNode>(o, s, a, &shared));
      } else {
        hosted.push_back(Host("follower-" + std::to_string(a), std::make_shared<FollowerNode>(o, s, a, &shared)));
      }
    }
    spdlog::info("{}: {} agents on one participant: {}{}", bo.name, agents.size(), FormatAgentList(agents, n),
                 followers.empty() ? "" : "; the followers' real-time loops on one thread");
    std::vector<int> codes(hosted.size(), kExitDone);
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < hosted.size(); ++k)
      threads.emplace_back([&, k] { codes[k] = RunOne(hosted[k], realtime); });
    if (!followers.empty()) {
      std::vector<FollowerNode*> raw;
      raw.reserve(followers.size());
      for (auto& f : followers) raw.push_back(f.get());
      RaiseLoopPriority();
      try {
        for (int c : RunFollowersRealtime(raw, s.Steps(), *shared.bus)) worse(c);
      } catch (const std::exception& e) {
        spdlog::error("{}: the followers' loop: {}", bo.name, e.what());
        for (auto& f : followers) f->runtime().Finish(AgentState::kFailed, -1, e.what(), 2.0);
        worse(kExitFailed);
      }
    }
    for (auto& t : threads) t.join();
    for (int c : codes) worse(c);
  } catch (...) {
    shared.bus->Shutdown();  // before any node (and its readers) goes
    throw;
  }
  shared.bus->Shutdown();
  return code;
}

}  // namespace ftc::bus
