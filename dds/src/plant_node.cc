#include <spdlog/spdlog.h>

#include "ftc/dds/nodes.h"

namespace ftc::bus {

PlantNode::PlantNode(const NodeOptions& o, const Scenario& s) : scenario_(s) {
  const Qos data = o.mode == "realtime" ? Qos::kRealtime : Qos::kLockstep;
  rt_ = std::make_unique<NodeRuntime>(o, s.n() + 1, "plant", s.n() + 1);
  for (int a = 0; a <= s.n(); ++a) {
    plant_out_.push_back(rt_->bus().MakeWriter<ftc_msgs::PlantState>(PlantTopic(a), data));
    control_in_.push_back(rt_->bus().MakeReader<ftc_msgs::Control>(ControlTopic(a), data));
  }
}

PlantNode::~PlantNode() { rt_->bus().Shutdown(); }

int PlantNode::Run() {
  std::vector<Expectation> e;
  for (int a = 0; a <= scenario_.n(); ++a) {
    const std::string who = a == 0 ? "the leader" : "follower " + std::to_string(a);
    Writer<ftc_msgs::PlantState>* w = plant_out_[static_cast<std::size_t>(a)].get();
    Reader<ftc_msgs::Control>* r = control_in_[static_cast<std::size_t>(a)].get();
    e.push_back({who + " reading " + PlantTopic(a), [w] { return w->Matched(); }, 1});
    e.push_back({who + " on " + ControlTopic(a), [r] { return r->Matched(); }, 1});
  }
  if (!rt_->WaitMatched(e)) return kExitFailed;
  if (!rt_->WaitStart(nullptr)) {
    rt_->Report(AgentState::kStopped, -1, "stopped before start");
    return kExitStopped;
  }
  return rt_->options().mode == "realtime" ? RunRealtime() : RunLockstep();
}

int PlantNode::RunLockstep() {
  const int n = scenario_.n();
  const double h = scenario_.Period();
  const int substeps = scenario_.SubSteps();
  const long long steps = scenario_.Steps();
  std::vector<PlantState> state(static_cast<std::size_t>(n) + 1);
  state[0] = {scenario_.leader.x0, scenario_.leader.v0};
  for (int i = 1; i <= n; ++i) state[static_cast<std::size_t>(i)] = {scenario_.followers[static_cast<std::size_t>(i - 1)].x0,
                                                                     scenario_.followers[static_cast<std::size_t>(i - 1)].v0};
  std::vector<ftc_msgs::Control> u(static_cast<std::size_t>(n) + 1);
  std::string why;
  auto who = [](int a) { return a == 0 ? std::string("the leader") : "follower " + std::to_string(a); };
  for (long long k = 0;; ++k) {
    const std::int64_t stamp = WallClockNs();
    for (int a = 0; a <= n; ++a) {
      if (!plant_out_[static_cast<std::size_t>(a)]->Write(ToMsg(a, k, state[static_cast<std::size_t>(a)], stamp), &why)) {
        rt_->Finish(AgentState::kFailed, k - 1, "publishing the state of " + who(a) + " for period " + std::to_string(k) + ": " + why);
        return kExitFailed;
      }
    }
    if (k == steps) break;
    auto ready = [&] {
      for (auto& r : control_in_) {
        if (!HasPeriod(*r, k)) return false;
      }
      return true;
    };
    auto describe = [&] {
      std::string w;
      for (int a = 0; a <= n; ++a) {
        if (!HasPeriod(*control_in_[static_cast<std::size_t>(a)], k)) w += (w.empty() ? "" : ", ") + who(a);
      }
      return w;
    };
    const auto w = rt_->WaitInputs(ready, describe, k);
    if (w == NodeRuntime::Wait::kStopped) {
      rt_->Report(AgentState::kStopped, k - 1, "stopped at period " + std::to_string(k));
      return kExitStopped;
    }
    if (w == NodeRuntime::Wait::kTimedOut) {
      std::string what;
      {
        auto lock = rt_->bus().Lock();
        what = describe();
      }
      rt_->Finish(AgentState::kFailed, k - 1, "no control from " + what + " for period " + std::to_string(k));
      return kExitFailed;
    }
    {
      auto lock = rt_->bus().Lock();
      for (int a = 0; a <= n; ++a) TakePeriod(*control_in_[static_cast<std::size_t>(a)], k, &u[static_cast<std::size_t>(a)]);
    }
    for (int a = 0; a <= n; ++a) {
      if (auto bad = Check(u[static_cast<std::size_t>(a)], a)) {
        rt_->Finish(AgentState::kFailed, k - 1, "rejected input: " + *bad);
        return kExitFailed;
      }
    }
    const double t = static_cast<double>(k) * h;
    state[0] = PlantAdvance(state[0], u[0].u(), nullptr, t, h, substeps);
    for (int i = 1; i <= n; ++i) {
      state[static_cast<std::size_t>(i)] = PlantAdvance(state[static_cast<std::size_t>(i)], u[static_cast<std::size_t>(i)].u(),
                                                        &scenario_.followers[static_cast<std::size_t>(i - 1)].disturbance, t, h, substeps);
    }
    rt_->Progress(k);
  }
  rt_->Finish(AgentState::kDone, steps, "");
  return kExitDone;
}

}  // namespace ftc::bus
