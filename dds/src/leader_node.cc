#include <spdlog/spdlog.h>

#include <filesystem>

#include "ftc/dds/nodes.h"

namespace ftc::bus {

LeaderNode::LeaderNode(const NodeOptions& o, const Scenario& s) : scenario_(s) {
  for (double b : s.graph.leader_links) linked_followers_ += b > 0.0 ? 1 : 0;
  const Qos data = o.mode == "realtime" ? Qos::kRealtime : Qos::kLockstep;
  rt_ = std::make_unique<NodeRuntime>(o, 0, "leader", s.n() + 1);
  leader_out_ = rt_->bus().MakeWriter<ftc_msgs::LeaderState>(kLeaderTopic, data);
  control_out_ = rt_->bus().MakeWriter<ftc_msgs::Control>(ControlTopic(0), data);
  plant_in_ = rt_->bus().MakeReader<ftc_msgs::PlantState>(PlantTopic(0), data);
  std::filesystem::create_directories(o.run_dir + "/records");
  record_ = std::make_unique<RecordWriter>(rt_->RecordPath(), RecordKind::kLeader, 0, kLeaderFields, s.Steps() + 1);
}

LeaderNode::~LeaderNode() {
  rt_->bus().Shutdown();
}

int LeaderNode::Run() {
  std::vector<Expectation> e;
  e.push_back({"followers with b_i > 0 reading " + std::string(kLeaderTopic), [this] { return leader_out_->Matched(); },
               linked_followers_});
  e.push_back({"the plant reading " + ControlTopic(0), [this] { return control_out_->Matched(); }, 1});
  e.push_back({"the plant on " + PlantTopic(0), [this] { return plant_in_->Matched(); }, 1});
  if (auto code = MatchAndStart(*rt_, e, &t0_ns_)) return *code;
  return rt_->options().mode == "realtime" ? RunRealtime() : RunLockstep();
}

int LeaderNode::RunLockstep() {
  const double h = scenario_.Period();
  const long long steps = scenario_.Steps();
  ftc_msgs::PlantState plant;
  std::string why;
  for (long long k = 0; k <= steps; ++k) {
    const auto w =
        rt_->WaitInputs([&] { return HasPeriod(*plant_in_, k); }, [] { return std::string("the plant"); }, k);
    if (w == NodeRuntime::Wait::kStopped) {
      rt_->Report(AgentState::kStopped, k - 1, "stopped at period " + std::to_string(k));
      return kExitStopped;
    }
    if (w == NodeRuntime::Wait::kTimedOut) {
      rt_->Finish(AgentState::kFailed, k - 1, "no plant state for period " + std::to_string(k));
      return kExitFailed;
    }
    {
      auto lock = rt_->bus().Lock();
      TakePeriod(*plant_in_, k, &plant);
    }
    if (auto bad = Check(plant, 0)) {
      rt_->Finish(AgentState::kFailed, k - 1, "rejected input: " + *bad);
      return kExitFailed;
    }
    const PlantState x0 = FromMsg(plant);
    const double u0 = LeaderInput(scenario_, static_cast<double>(k) * h);
    const double rec[kLeaderFields] = {x0.x, x0.v, u0};
    record_->Append(k, rec);
    if (!leader_out_->Write(ToLeaderMsg(k, x0, WallClockNs()), &why) ||
        (k < steps && !control_out_->Write(ToControlMsg(0, k, u0, WallClockNs()), &why))) {
      rt_->Finish(AgentState::kFailed, k, "publishing period " + std::to_string(k) + ": " + why);
      return kExitFailed;
    }
    rt_->Progress(k);
  }
  rt_->Finish(AgentState::kDone, steps, "");
  return kExitDone;
}

}  // namespace ftc::bus
