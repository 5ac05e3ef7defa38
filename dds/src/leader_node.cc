#include <spdlog/spdlog.h>

#include <filesystem>

#include "ftc/dds/nodes.h"

namespace ftc::bus {

LeaderNode::LeaderNode(const NodeOptions& o, const Scenario& s, const SharedBus* shared) : scenario_(s) {
  linked_followers_ = LeaderLinksOverSchedule(s.graph);  // b_i > 0 in some phase of the schedule
  const Qos data = o.mode == Mode::kRealtime ? Qos::kRealtime : Qos::kLockstep;
  rt_ = std::make_unique<NodeRuntime>(o, 0, "leader", s.n() + 1, shared);
  // A follower may lack a leader sample the plant's window back (kLockstepWindow), the plant
  // only the last control.
  leader_out_ =
      rt_->MakeWriter<ftc_msgs::LeaderState>(kLeaderTopic, data, static_cast<std::size_t>(kLockstepWindow) + 2);
  control_out_ = rt_->MakeWriter<ftc_msgs::Control>(ControlTopic(0), data, 1);
  plant_in_ = rt_->MakeReader<ftc_msgs::PlantState>(PlantTopic(0), data);
  std::filesystem::create_directories(o.run_dir + "/records");
  record_ =
      std::make_unique<RecordWriter>(rt_->RecordPath(), RecordKind::kLeader, 0, kLeaderFields * d_, s.Steps() + 1);
}

LeaderNode::~LeaderNode() {
  rt_->ShutdownOwnBus();
}

int LeaderNode::Run() {
  std::vector<Expectation> e;
  e.push_back({"followers with b_i > 0 reading " + std::string(kLeaderTopic), [this] { return leader_out_->Matched(); },
               linked_followers_});
  e.push_back({"the plant reading " + ControlTopic(0), [this] { return control_out_->Matched(); }, 1});
  e.push_back({"the plant on " + PlantTopic(0), [this] { return plant_in_->Matched(); }, 1});
  if (auto code = MatchAndStart(*rt_, e, &t0_ns_)) return *code;
  return rt_->options().mode == Mode::kRealtime ? RunRealtime() : RunLockstep();
}

// Lock-step: LockstepDriver calls this on the thread that delivers the plant's state (node.h).
bool LeaderNode::StepLockstep() {
  LockstepDriver& d = *lockstep_;
  const long long k = d.period();
  const long long steps = scenario_.Steps();
  ftc_msgs::PlantState plant;
  {
    auto lock = rt_->bus().Lock();
    if (!TakePeriod(*plant_in_, k, &plant)) return false;
  }
  if (auto bad = Rejection(plant, 0, limits_)) return d.Fail(k - 1, "rejected input: " + *bad);
  // Axis by axis, each with its own leader input (docs/dimensions.md).
  PerAxis<PlantState> x0{};
  PerAxis<double> u0{};
  double rec[kLeaderFields * kMaxDimension];
  for (int a = 0; a < d_; ++a) {
    const auto ax = static_cast<std::size_t>(a);
    x0[ax] = FromMsg(plant, a);
    u0[ax] = LeaderInput(axes_[ax], static_cast<double>(k) * scenario_.Period());
    LeaderFieldsOf(rec, a, x0[ax], u0[ax]);
  }
  if (!record_->Append(k, rec)) return d.Fail(k, "recording period " + std::to_string(k) + ": " + record_->error());
  std::string why;
  if (!leader_out_->Write(ToLeaderMsg(k, x0.data(), d_, WallClockNs()), &why) ||
      (k < steps && !control_out_->Write(ToControlMsg(0, k, u0.data(), d_, WallClockNs()), &why)))
    return d.Fail(k, "publishing period " + std::to_string(k) + ": " + why);
  d.SetPeriod(k + 1);
  return k < steps || d.Done(steps);
}

int LeaderNode::RunLockstep() {
  lockstep_ = std::make_unique<LockstepDriver>(
      *rt_, [this] { return StepLockstep(); }, [this](long long k) { return HasPeriod(*plant_in_, k); },
      [](long long) { return std::string("the plant"); });
  return lockstep_->Run();
}

}  // namespace ftc::bus
