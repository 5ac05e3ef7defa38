#include "ftc/dds/translate.h"

#include <algorithm>
#include <array>

#include <cmath>
#include <sstream>

namespace ftc::bus {

namespace {
using Vec = std::array<double, 3>;  // an IDL d-vector (double x[3])
static_assert(kMaxDimension == 3, "idl/ftc_msgs.idl's vectors hold kMaxDimension entries");

/// Entries 0..d-1 from get(axis), the rest 0 (d is clamped to the vector's size).
template <typename Get>
Vec Fill(int d, Get get) {
  Vec v{};
  for (int a = 0; a < std::min(d, kMaxDimension); ++a) v[static_cast<std::size_t>(a)] = get(a);
  return v;
}
}  // namespace

ftc_msgs::Estimate ToMsg(int agent, long long step, const LeaderEstimate* e, int d, long long stamp_ns) {
  ftc_msgs::Estimate m;
  m.agent(static_cast<std::uint32_t>(agent));
  m.step(step);
  m.xhat(Fill(d, [&](int a) { return e[a].xhat; }));
  m.vhat(Fill(d, [&](int a) { return e[a].vhat; }));
  m.stamp_ns(stamp_ns);
  return m;
}

ftc_msgs::LeaderState ToLeaderMsg(long long step, const PlantState* p, int d, long long stamp_ns) {
  ftc_msgs::LeaderState m;
  m.step(step);
  m.x(Fill(d, [&](int a) { return p[a].x; }));
  m.v(Fill(d, [&](int a) { return p[a].v; }));
  m.stamp_ns(stamp_ns);
  return m;
}

ftc_msgs::PlantState ToMsg(int agent, long long step, const PlantState* p, int d, long long stamp_ns) {
  ftc_msgs::PlantState m;
  m.agent(static_cast<std::uint32_t>(agent));
  m.step(step);
  m.x(Fill(d, [&](int a) { return p[a].x; }));
  m.v(Fill(d, [&](int a) { return p[a].v; }));
  m.stamp_ns(stamp_ns);
  return m;
}

ftc_msgs::Control ToControlMsg(int agent, long long step, const double* u, int d, long long stamp_ns) {
  ftc_msgs::Control m;
  m.agent(static_cast<std::uint32_t>(agent));
  m.step(step);
  m.u(Fill(d, [&](int a) { return u[a]; }));
  m.stamp_ns(stamp_ns);
  return m;
}

LeaderEstimate FromMsg(const ftc_msgs::Estimate& m, int a) {
  const auto i = static_cast<std::size_t>(a);
  return {m.xhat()[i], m.vhat()[i]};
}
PlantState FromMsg(const ftc_msgs::LeaderState& m, int a) {
  const auto i = static_cast<std::size_t>(a);
  return {m.x()[i], m.v()[i]};
}
PlantState FromMsg(const ftc_msgs::PlantState& m, int a) {
  const auto i = static_cast<std::size_t>(a);
  return {m.x()[i], m.v()[i]};
}

namespace {
std::string Who(int agent) {
  return agent == 0 ? "the leader" : "follower " + std::to_string(agent);
}
std::optional<std::string> Bad(const std::string& topic, const std::string& what) {
  return topic + ": " + what;
}

/// Every entry of v plausible: the first l.axes finite and within `limit`, the rest exactly 0.
bool Within(const Vec& v, double limit, const PlausibleLimits& l) {
  for (std::size_t a = 0; a < v.size(); ++a) {
    const bool used = static_cast<int>(a) < l.axes;
    if (used ? !(std::isfinite(v[a]) && std::fabs(v[a]) <= limit) : v[a] != 0.0) return false;
  }
  return true;
}

/// Why the vector `name` is not plausible (Within), or nothing. An entry is named by the value's
/// name alone in a run on a line ("xhat"), with its axis otherwise ("xhat_2").
std::optional<std::string> Value(const std::string& topic, const std::string& who, const char* name, const Vec& v,
                                 long long step, double limit, const PlausibleLimits& l) {
  for (std::size_t a = 0; a < v.size(); ++a) {
    std::ostringstream o;
    o << who << " sent " << name;
    if (l.axes > 1 || static_cast<int>(a) >= l.axes) o << "_" << a + 1;
    if (static_cast<int>(a) >= l.axes) {
      if (v[a] == 0.0) continue;
      o << " = " << v[a] << " for period " << step << ", but the run has dimension " << l.axes
        << ": entries beyond it must be 0 (a sender of another run or a forged sample)";
      return Bad(topic, o.str());
    }
    if (!std::isfinite(v[a])) {
      std::ostringstream f;
      f << who << " sent non-finite " << name;
      if (l.axes > 1) f << "_" << a + 1;
      f << " = " << v[a] << " for period " << step;
      return Bad(topic, f.str());
    }
    if (std::fabs(v[a]) > limit) {
      o << " = " << v[a] << " for period " << step << ", beyond the scenario's plausible " << limit
        << " (a diverging or forged sender)";
      return Bad(topic, o.str());
    }
  }
  return std::nullopt;
}
}  // namespace

bool Plausible(const ftc_msgs::Estimate& m, int expected_agent, const PlausibleLimits& l) {
  return static_cast<int>(m.agent()) == expected_agent && m.step() >= 0 && Within(m.xhat(), l.state, l) &&
         Within(m.vhat(), l.state, l);
}
bool Plausible(const ftc_msgs::LeaderState& m, int /*expected_agent: the leader*/, const PlausibleLimits& l) {
  return m.step() >= 0 && Within(m.x(), l.state, l) && Within(m.v(), l.state, l);
}
bool Plausible(const ftc_msgs::PlantState& m, int expected_agent, const PlausibleLimits& l) {
  return static_cast<int>(m.agent()) == expected_agent && m.step() >= 0 && Within(m.x(), l.state, l) &&
         Within(m.v(), l.state, l);
}
bool Plausible(const ftc_msgs::Control& m, int expected_agent, const PlausibleLimits& l) {
  return static_cast<int>(m.agent()) == expected_agent && m.step() >= 0 && Within(m.u(), l.control, l);
}

std::optional<std::string> Check(const ftc_msgs::Estimate& m, int expected_agent, const PlausibleLimits& l) {
  const std::string topic = EstimateTopic(expected_agent);
  if (static_cast<int>(m.agent()) != expected_agent)
    return Bad(topic,
               "sample claims to come from agent " + std::to_string(m.agent()) + ", expected " + Who(expected_agent));
  if (m.step() < 0) return Bad(topic, "negative period " + std::to_string(m.step()) + " from " + Who(expected_agent));
  if (auto bad = Value(topic, Who(expected_agent), "xhat", m.xhat(), m.step(), l.state, l)) return bad;
  return Value(topic, Who(expected_agent), "vhat", m.vhat(), m.step(), l.state, l);
}

std::optional<std::string> Check(const ftc_msgs::LeaderState& m, int /*expected_agent: the leader*/,
                                 const PlausibleLimits& l) {
  if (m.step() < 0) return Bad(kLeaderTopic, "negative period " + std::to_string(m.step()));
  if (auto bad = Value(kLeaderTopic, "the leader", "x0", m.x(), m.step(), l.state, l)) return bad;
  return Value(kLeaderTopic, "the leader", "v0", m.v(), m.step(), l.state, l);
}

std::optional<std::string> Check(const ftc_msgs::PlantState& m, int expected_agent, const PlausibleLimits& l) {
  const std::string topic = PlantTopic(expected_agent);
  if (static_cast<int>(m.agent()) != expected_agent)
    return Bad(topic, "sample is for agent " + std::to_string(m.agent()) + ", expected " + Who(expected_agent));
  if (m.step() < 0) return Bad(topic, "negative period " + std::to_string(m.step()));
  if (auto bad = Value(topic, "the plant", "x", m.x(), m.step(), l.state, l)) return bad;
  return Value(topic, "the plant", "v", m.v(), m.step(), l.state, l);
}

std::optional<std::string> Check(const ftc_msgs::Control& m, int expected_agent, const PlausibleLimits& l) {
  const std::string topic = ControlTopic(expected_agent);
  if (static_cast<int>(m.agent()) != expected_agent)
    return Bad(topic,
               "sample claims to come from agent " + std::to_string(m.agent()) + ", expected " + Who(expected_agent));
  if (m.step() < 0) return Bad(topic, "negative period " + std::to_string(m.step()));
  return Value(topic, Who(expected_agent), "u", m.u(), m.step(), l.control, l);
}

std::string EstimateTopic(int agent) {
  return "ftc/est/" + std::to_string(agent);
}
std::string PlantTopic(int agent) {
  return "ftc/plant/" + std::to_string(agent);
}
std::string ControlTopic(int agent) {
  return "ftc/control/" + std::to_string(agent);
}

TopicGrant GrantOf(const Graph& g, int agent) {
  const int n = g.n;
  TopicGrant t;
  if (agent < 0) {
    t.publish = {kRunControlTopic};
    t.subscribe = {kStatusTopic};
    return t;
  }
  t.publish = {kStatusTopic};
  t.subscribe = {kRunControlTopic};
  if (agent == 0) {
    t.publish.insert(t.publish.end(), {kLeaderTopic, ControlTopic(0)});
    t.subscribe.push_back(PlantTopic(0));
  } else if (agent <= n) {
    t.publish.insert(t.publish.end(), {EstimateTopic(agent), ControlTopic(agent)});
    // Every phase of a switching schedule: a follower reads the union of its neighbours.
    std::vector<std::string> heard;
    bool leader = false;
    for (std::size_t p = 0; p <= g.schedule.size(); ++p) {
      const Graph phase = PhaseGraph(g, p);
      for (const Edge& e : phase.edges) {  // directed: [i, j] means i hears j, so only i reads est/j
        if (e.i == agent) heard.push_back(EstimateTopic(e.j));
        if (e.j == agent && !g.directed) heard.push_back(EstimateTopic(e.i));
      }
      leader = leader || phase.leader_links.at(static_cast<std::size_t>(agent - 1)) > 0.0;
    }
    for (const std::string& topic : heard) {  // once each, in the order first met
      if (std::find(t.subscribe.begin(), t.subscribe.end(), topic) == t.subscribe.end()) t.subscribe.push_back(topic);
    }
    t.subscribe.push_back(PlantTopic(agent));
    if (leader) t.subscribe.push_back(kLeaderTopic);
  } else {
    for (int a = 0; a <= n; ++a) {
      t.publish.push_back(PlantTopic(a));
      t.subscribe.push_back(ControlTopic(a));
    }
  }
  return t;
}

const char* StateName(AgentState s) {
  switch (s) {
    case AgentState::kStarting:
      return "starting";
    case AgentState::kReady:
      return "ready";
    case AgentState::kRunning:
      return "running";
    case AgentState::kDone:
      return "done";
    case AgentState::kFailed:
      return "failed";
    case AgentState::kStopped:
      return "stopped";
  }
  return "?";
}

}  // namespace ftc::bus
