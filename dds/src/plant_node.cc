#include <spdlog/spdlog.h>

#include <filesystem>

#include "ftc/dds/nodes.h"

namespace ftc::bus {

PlantNode::PlantNode(const NodeOptions& o, const Scenario& s) : scenario_(s) {
  const Qos data = o.mode == "realtime" ? Qos::kRealtime : Qos::kLockstep;
  rt_ = std::make_unique<NodeRuntime>(o, s.n() + 1, "plant", s.n() + 1);
  for (int a = 0; a <= s.n(); ++a) {
    plant_out_.push_back(rt_->bus().MakeWriter<ftc_msgs::PlantState>(PlantTopic(a), data));
    control_in_.push_back(rt_->bus().MakeReader<ftc_msgs::Control>(ControlTopic(a), data));
  }
  if (o.mode == "realtime") {
    std::filesystem::create_directories(o.run_dir + "/records");
    record_ =
        std::make_unique<RecordWriter>(rt_->RecordPath(), RecordKind::kPlant, s.n() + 1, 2 + 2 * s.n(), s.Steps() + 1);
  }
}

PlantNode::~PlantNode() {
  rt_->bus().Shutdown();
}

int PlantNode::Run() {
  std::vector<Expectation> e;
  for (int a = 0; a <= scenario_.n(); ++a) {
    const std::string who = a == 0 ? "the leader" : "follower " + std::to_string(a);
    Writer<ftc_msgs::PlantState>* w = plant_out_[static_cast<std::size_t>(a)].get();
    Reader<ftc_msgs::Control>* r = control_in_[static_cast<std::size_t>(a)].get();
    e.push_back({who + " reading " + PlantTopic(a), [w] { return w->Matched(); }, 1});
    e.push_back({who + " on " + ControlTopic(a), [r] { return r->Matched(); }, 1});
  }
  if (auto code = MatchAndStart(*rt_, e, &t0_ns_)) return *code;
  return rt_->options().mode == "realtime" ? RunRealtime() : RunLockstep();
}

int PlantNode::RunLockstep() {
  // The agents' plants are decoupled: agent a is advanced to k+1 as soon as its control of
  // period k arrives (same PlantAdvance, same bits as the simulator). No agent runs more than
  // kWindow periods ahead of the slowest, which bounds every queue (KEEP_LAST 32).
  constexpr long long kWindow = 8;
  const int n = scenario_.n();
  const double h = scenario_.Period();
  const int substeps = scenario_.SubSteps();
  const long long steps = scenario_.Steps();
  const auto na = static_cast<std::size_t>(n) + 1;
  std::vector<PlantState> state(na);
  std::vector<long long> next(na, 0);  // period whose control agent a must send next
  state[0] = {scenario_.leader.x0, scenario_.leader.v0};
  for (int i = 1; i <= n; ++i)
    state[static_cast<std::size_t>(i)] = {scenario_.followers[static_cast<std::size_t>(i - 1)].x0,
                                          scenario_.followers[static_cast<std::size_t>(i - 1)].v0};
  std::string why;
  auto who = [](int a) { return a == 0 ? std::string("the leader") : "follower " + std::to_string(a); };
  auto publish = [&](int a) {
    const auto ua = static_cast<std::size_t>(a);
    return plant_out_[ua]->Write(ToMsg(a, next[ua], state[ua], WallClockNs()), &why);
  };
  for (int a = 0; a <= n; ++a) {
    if (!publish(a)) {
      rt_->Finish(AgentState::kFailed, -1, "publishing the state of " + who(a) + " for period 0: " + why);
      return kExitFailed;
    }
  }
  std::vector<ftc_msgs::Control> u(na);
  std::vector<bool> got(na, false);
  for (;;) {
    long long slowest = steps;
    for (auto k : next) slowest = std::min(slowest, k);
    if (slowest >= steps) break;
    auto can_advance = [&](std::size_t a) { return next[a] < steps && next[a] < slowest + kWindow; };
    auto ready = [&] {
      for (std::size_t a = 0; a < na; ++a) {
        if (can_advance(a) && HasPeriod(*control_in_[a], next[a])) return true;
      }
      return false;
    };
    auto describe = [&] {
      std::string w;
      for (std::size_t a = 0; a < na; ++a) {
        if (next[a] == slowest && !HasPeriod(*control_in_[a], next[a]))
          w += (w.empty() ? "" : ", ") + who(static_cast<int>(a));
      }
      return w;
    };
    const auto w = rt_->WaitInputs(ready, describe, slowest);
    if (w == NodeRuntime::Wait::kStopped) {
      rt_->Report(AgentState::kStopped, slowest - 1, "stopped at period " + std::to_string(slowest));
      return kExitStopped;
    }
    if (w == NodeRuntime::Wait::kTimedOut) {
      std::string what;
      {
        auto lock = rt_->bus().Lock();
        what = describe();
      }
      rt_->Finish(AgentState::kFailed, slowest - 1,
                  "no control from " + what + " for period " + std::to_string(slowest));
      return kExitFailed;
    }
    {
      auto lock = rt_->bus().Lock();
      for (std::size_t a = 0; a < na; ++a) got[a] = can_advance(a) && TakePeriod(*control_in_[a], next[a], &u[a]);
    }
    for (std::size_t a = 0; a < na; ++a) {
      if (!got[a]) continue;
      const int ai = static_cast<int>(a);
      if (auto bad = Check(u[a], ai)) {
        rt_->Finish(AgentState::kFailed, slowest - 1, "rejected input: " + *bad);
        return kExitFailed;
      }
      const double t = static_cast<double>(next[a]) * h;
      const Signal* disturbance = a == 0 ? nullptr : &scenario_.followers[a - 1].disturbance;
      state[a] = PlantAdvance(state[a], u[a].u(), disturbance, t, h, substeps);
      ++next[a];
      if (!publish(ai)) {
        rt_->Finish(AgentState::kFailed, next[a] - 1,
                    "publishing the state of " + who(ai) + " for period " + std::to_string(next[a]) + ": " + why);
        return kExitFailed;
      }
    }
    rt_->Progress(slowest);
  }
  rt_->Finish(AgentState::kDone, steps, "");
  return kExitDone;
}

}  // namespace ftc::bus
