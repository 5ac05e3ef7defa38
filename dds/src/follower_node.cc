#include <spdlog/spdlog.h>

#include <filesystem>
#include <functional>

#include "ftc/dds/nodes.h"
#include "ftc/graph.h"
#include "ftc/metrics.h"

namespace ftc::bus {

FollowerNode::FollowerNode(const NodeOptions& o, const Scenario& s, int index) : scenario_(s) {
  const GraphModel g = BuildGraphModel(s.graph);
  const Design d = ComputeDesign(s, g);
  config_ = MakeFollowerConfig(s, d, g, index);
  const bool rt = o.mode == "realtime";
  const Qos data = rt ? Qos::kRealtime : Qos::kLockstep;
  rt_ = std::make_unique<NodeRuntime>(o, index, "follower-" + std::to_string(index), s.n() + 1);
  est_out_ = rt_->bus().MakeWriter<ftc_msgs::Estimate>(EstimateTopic(index), data);
  control_out_ = rt_->bus().MakeWriter<ftc_msgs::Control>(ControlTopic(index), data);
  for (const Neighbour& m : config_.neighbours)
    est_in_.push_back(rt_->bus().MakeReader<ftc_msgs::Estimate>(EstimateTopic(m.j), data));
  plant_in_ = rt_->bus().MakeReader<ftc_msgs::PlantState>(PlantTopic(index), data);
  if (config_.b > 0.0) leader_in_ = rt_->bus().MakeReader<ftc_msgs::LeaderState>(kLeaderTopic, data);
  std::string topics;
  for (const Neighbour& m : config_.neighbours) topics += EstimateTopic(m.j) + " ";
  topics += PlantTopic(index) + (leader_in_ ? std::string(" ") + kLeaderTopic : "");
  spdlog::info("follower {}: subscribes to {}", index, topics);
  std::filesystem::create_directories(o.run_dir + "/records");
  record_ =
      std::make_unique<RecordWriter>(rt_->RecordPath(), RecordKind::kFollower, index, kFollowerFields, s.Steps() + 1);
}

FollowerNode::~FollowerNode() {
  rt_->bus().Shutdown();
}

int FollowerNode::Run() {
  std::vector<Expectation> e;
  e.push_back({"estimate readers on " + EstimateTopic(config_.index), [this] { return est_out_->Matched(); },
               static_cast<int>(config_.neighbours.size())});
  e.push_back({"the plant reading " + ControlTopic(config_.index), [this] { return control_out_->Matched(); }, 1});
  for (std::size_t n = 0; n < est_in_.size(); ++n) {
    Reader<ftc_msgs::Estimate>* r = est_in_[n].get();
    e.push_back(
        {"neighbour " + std::to_string(config_.neighbours[n].j) + " on " + EstimateTopic(config_.neighbours[n].j),
         [r] { return r->Matched(); }, 1});
  }
  e.push_back({"the plant on " + PlantTopic(config_.index), [this] { return plant_in_->Matched(); }, 1});
  if (leader_in_)
    e.push_back({"the leader on " + std::string(kLeaderTopic), [this] { return leader_in_->Matched(); }, 1});
  if (auto code = MatchAndStart(*rt_, e, &t0_ns_)) return *code;
  return rt_->options().mode == "realtime" ? RunRealtime() : RunLockstep();
}

int FollowerNode::RunLockstep() {
  const double h = scenario_.Period();
  const long long steps = scenario_.Steps();
  const int i = config_.index;
  LeaderEstimate own{scenario_.followers[static_cast<std::size_t>(i - 1)].xhat0,
                     scenario_.followers[static_cast<std::size_t>(i - 1)].vhat0};
  std::vector<NeighbourEstimate> nb(config_.neighbours.size());
  std::vector<ftc_msgs::Estimate> est(config_.neighbours.size());
  ftc_msgs::PlantState plant;
  ftc_msgs::LeaderState leader;
  std::string why;
  if (!est_out_->Write(ToMsg(i, 0, own, WallClockNs()), &why)) {
    rt_->Finish(AgentState::kFailed, -1, "publishing the estimate of period 0: " + why);
    return kExitFailed;
  }
  auto fail_wait = [&](NodeRuntime::Wait w, long long k, const std::function<std::string()>& describe) {
    if (w == NodeRuntime::Wait::kStopped) {
      rt_->Report(AgentState::kStopped, k - 1, "stopped at period " + std::to_string(k));
      return kExitStopped;
    }
    std::string what;
    {
      auto lock = rt_->bus().Lock();
      what = describe();
    }
    rt_->Finish(AgentState::kFailed, k - 1,
                "no input from " + what + " for period " + std::to_string(k) + " within " +
                    std::to_string(rt_->options().input_timeout_s) + " s");
    return kExitFailed;
  };
  auto reject = [&](const std::string& bad, long long k) {
    spdlog::error("follower {}: rejected input: {}", i, bad);
    rt_->Finish(AgentState::kFailed, k - 1, "rejected input: " + bad);
    return kExitFailed;
  };
  for (long long k = 0; k <= steps; ++k) {
    // One wait per period for every input of period k: each wake-up is a context switch, and
    // context switches are most of a lock-step period's CPU time (docs/dds.md). The plant's
    // round trip is the critical path, so the control goes out first.
    auto ready = [&] {
      if (leader_in_ && !HasPeriod(*leader_in_, k)) return false;
      for (auto& r : est_in_) {
        if (!HasPeriod(*r, k)) return false;
      }
      return HasPeriod(*plant_in_, k);
    };
    auto describe = [&] {
      std::string w;
      auto add = [&w](const std::string& what) { w += (w.empty() ? "" : ", ") + what; };
      if (leader_in_ && !HasPeriod(*leader_in_, k)) add("the leader");
      for (std::size_t n = 0; n < est_in_.size(); ++n) {
        if (!HasPeriod(*est_in_[n], k)) add("follower " + std::to_string(config_.neighbours[n].j));
      }
      if (!HasPeriod(*plant_in_, k)) add("the plant");
      return w;
    };
    const auto w = rt_->WaitInputs(ready, describe, k);
    if (w != NodeRuntime::Wait::kReady) return fail_wait(w, k, describe);
    {
      auto lock = rt_->bus().Lock();
      if (leader_in_) TakePeriod(*leader_in_, k, &leader);
      for (std::size_t n = 0; n < est_in_.size(); ++n) TakePeriod(*est_in_[n], k, &est[n]);
      TakePeriod(*plant_in_, k, &plant);
    }
    std::optional<std::string> bad;
    if (leader_in_) bad = Check(leader);
    for (std::size_t n = 0; n < est.size() && !bad; ++n) bad = Check(est[n], config_.neighbours[n].j);
    if (!bad) bad = Check(plant, i);
    if (bad) return reject(*bad, k);
    for (std::size_t n = 0; n < est.size(); ++n) {
      const LeaderEstimate e = FromMsg(est[n]);
      nb[n] = {config_.neighbours[n].weight, e.xhat, e.vhat};
    }
    FollowerInput in;
    in.own = own;
    in.neighbours = nb.data();
    in.neighbour_count = nb.size();
    if (leader_in_) in.leader = FromMsg(leader);
    in.plant = FromMsg(plant);
    const double t = static_cast<double>(k) * h;
    const LeaderEstimate next = FollowerObserve(config_, in, t, h);
    auto diverged = [&](double v) { return !std::isfinite(v) || std::fabs(v) > kDivergenceLimit; };
    if (diverged(next.xhat) || diverged(next.vhat)) {
      // Never sent to the neighbours: they would reject it and blame this follower's topic.
      rt_->Finish(AgentState::kFailed, k,
                  "diverged at t = " + std::to_string(t) + " s (period " + std::to_string(k) +
                      "): the estimate became " + std::to_string(next.xhat) + ", " + std::to_string(next.vhat));
      return kExitFailed;
    }
    const double u = FollowerControl(config_, in, next, t, h);
    const double rec[kFollowerFields] = {in.plant.x, in.plant.v, own.xhat, own.vhat, u};
    record_->Append(k, rec);
    if (diverged(u)) {
      rt_->Finish(
          AgentState::kFailed, k,
          "diverged at t = " + std::to_string(t) + " s (period " + std::to_string(k) + "): u = " + std::to_string(u));
      return kExitFailed;
    }
    rt_->Progress(k);
    if (k == steps) break;
    if (!control_out_->Write(ToControlMsg(i, k, u, WallClockNs()), &why)) {
      rt_->Finish(AgentState::kFailed, k, "publishing the control of period " + std::to_string(k) + ": " + why);
      return kExitFailed;
    }
    if (!est_out_->Write(ToMsg(i, k + 1, next, WallClockNs()), &why)) {
      rt_->Finish(AgentState::kFailed, k, "publishing the estimate of period " + std::to_string(k + 1) + ": " + why);
      return kExitFailed;
    }
    own = next;
  }
  rt_->Finish(AgentState::kDone, steps, "");
  return kExitDone;
}

}  // namespace ftc::bus
