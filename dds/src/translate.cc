#include "ftc/dds/translate.h"

#include <algorithm>

#include <cmath>
#include <sstream>

namespace ftc::bus {

ftc_msgs::Estimate ToMsg(int agent, long long step, const LeaderEstimate& e, long long stamp_ns) {
  ftc_msgs::Estimate m;
  m.agent(static_cast<std::uint32_t>(agent));
  m.step(step);
  m.xhat(e.xhat);
  m.vhat(e.vhat);
  m.stamp_ns(stamp_ns);
  return m;
}

ftc_msgs::LeaderState ToLeaderMsg(long long step, const PlantState& p, long long stamp_ns) {
  ftc_msgs::LeaderState m;
  m.step(step);
  m.x(p.x);
  m.v(p.v);
  m.stamp_ns(stamp_ns);
  return m;
}

ftc_msgs::PlantState ToMsg(int agent, long long step, const PlantState& p, long long stamp_ns) {
  ftc_msgs::PlantState m;
  m.agent(static_cast<std::uint32_t>(agent));
  m.step(step);
  m.x(p.x);
  m.v(p.v);
  m.stamp_ns(stamp_ns);
  return m;
}

ftc_msgs::Control ToControlMsg(int agent, long long step, double u, long long stamp_ns) {
  ftc_msgs::Control m;
  m.agent(static_cast<std::uint32_t>(agent));
  m.step(step);
  m.u(u);
  m.stamp_ns(stamp_ns);
  return m;
}

LeaderEstimate FromMsg(const ftc_msgs::Estimate& m) {
  return {m.xhat(), m.vhat()};
}
PlantState FromMsg(const ftc_msgs::LeaderState& m) {
  return {m.x(), m.v()};
}
PlantState FromMsg(const ftc_msgs::PlantState& m) {
  return {m.x(), m.v()};
}

namespace {
std::string Who(int agent) {
  return agent == 0 ? "the leader" : "follower " + std::to_string(agent);
}
std::optional<std::string> Bad(const std::string& topic, const std::string& what) {
  return topic + ": " + what;
}
std::string Fmt(const char* name, double v, long long step) {
  std::ostringstream o;
  o << "non-finite " << name << " = " << v << " for period " << step;
  return o.str();
}
}  // namespace

namespace {
bool Within(double v, double limit) {
  return std::isfinite(v) && std::fabs(v) <= limit;
}
std::optional<std::string> Value(const std::string& topic, const std::string& who, const char* name, double v,
                                 long long step, double limit) {
  if (!std::isfinite(v)) return Bad(topic, who + " sent " + Fmt(name, v, step));
  if (std::fabs(v) > limit) {
    std::ostringstream o;
    o << who << " sent " << name << " = " << v << " for period " << step << ", beyond the scenario's plausible "
      << limit << " (a diverging or forged sender)";
    return Bad(topic, o.str());
  }
  return std::nullopt;
}
}  // namespace

bool Plausible(const ftc_msgs::Estimate& m, int expected_agent, const PlausibleLimits& l) {
  return static_cast<int>(m.agent()) == expected_agent && m.step() >= 0 && Within(m.xhat(), l.state) &&
         Within(m.vhat(), l.state);
}
bool Plausible(const ftc_msgs::LeaderState& m, int /*expected_agent: the leader*/, const PlausibleLimits& l) {
  return m.step() >= 0 && Within(m.x(), l.state) && Within(m.v(), l.state);
}
bool Plausible(const ftc_msgs::PlantState& m, int expected_agent, const PlausibleLimits& l) {
  return static_cast<int>(m.agent()) == expected_agent && m.step() >= 0 && Within(m.x(), l.state) &&
         Within(m.v(), l.state);
}
bool Plausible(const ftc_msgs::Control& m, int expected_agent, const PlausibleLimits& l) {
  return static_cast<int>(m.agent()) == expected_agent && m.step() >= 0 && Within(m.u(), l.control);
}

std::optional<std::string> Check(const ftc_msgs::Estimate& m, int expected_agent, const PlausibleLimits& l) {
  const std::string topic = EstimateTopic(expected_agent);
  if (static_cast<int>(m.agent()) != expected_agent)
    return Bad(topic,
               "sample claims to come from agent " + std::to_string(m.agent()) + ", expected " + Who(expected_agent));
  if (m.step() < 0) return Bad(topic, "negative period " + std::to_string(m.step()) + " from " + Who(expected_agent));
  if (auto bad = Value(topic, Who(expected_agent), "xhat", m.xhat(), m.step(), l.state)) return bad;
  return Value(topic, Who(expected_agent), "vhat", m.vhat(), m.step(), l.state);
}

std::optional<std::string> Check(const ftc_msgs::LeaderState& m, int /*expected_agent: the leader*/,
                                 const PlausibleLimits& l) {
  if (m.step() < 0) return Bad(kLeaderTopic, "negative period " + std::to_string(m.step()));
  if (auto bad = Value(kLeaderTopic, "the leader", "x0", m.x(), m.step(), l.state)) return bad;
  return Value(kLeaderTopic, "the leader", "v0", m.v(), m.step(), l.state);
}

std::optional<std::string> Check(const ftc_msgs::PlantState& m, int expected_agent, const PlausibleLimits& l) {
  const std::string topic = PlantTopic(expected_agent);
  if (static_cast<int>(m.agent()) != expected_agent)
    return Bad(topic, "sample is for agent " + std::to_string(m.agent()) + ", expected " + Who(expected_agent));
  if (m.step() < 0) return Bad(topic, "negative period " + std::to_string(m.step()));
  if (auto bad = Value(topic, "the plant", "x", m.x(), m.step(), l.state)) return bad;
  return Value(topic, "the plant", "v", m.v(), m.step(), l.state);
}

std::optional<std::string> Check(const ftc_msgs::Control& m, int expected_agent, const PlausibleLimits& l) {
  const std::string topic = ControlTopic(expected_agent);
  if (static_cast<int>(m.agent()) != expected_agent)
    return Bad(topic,
               "sample claims to come from agent " + std::to_string(m.agent()) + ", expected " + Who(expected_agent));
  if (m.step() < 0) return Bad(topic, "negative period " + std::to_string(m.step()));
  return Value(topic, Who(expected_agent), "u", m.u(), m.step(), l.control);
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
