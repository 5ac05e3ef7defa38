#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <mutex>

#include "ftc/dds/nodes.h"
#include "ftc/graph.h"
#include "ftc/metrics.h"

namespace ftc::bus {

FollowerNode::FollowerNode(const NodeOptions& o, const Scenario& s, int index, const SharedBus* shared) : scenario_(s) {
  const GraphModel g = BuildGraphModel(s.graph);
  const std::vector<GraphModel> models = ScheduleModels(s, g);  // one per graph of the schedule
  for (const Scenario& axis : axes_) plans_.push_back(MakeFollowerPlan(axis, ComputeDesign(axis, g), models, index));
  index_ = index;
  listeners_ = ListenersOverSchedule(models, index);
  const bool rt = o.mode == Mode::kRealtime;
  const Qos data = rt ? Qos::kRealtime : Qos::kLockstep;
  rt_ = std::make_unique<NodeRuntime>(o, index, "follower-" + std::to_string(index), s.n() + 1, shared);
  est_out_ = rt_->MakeWriter<ftc_msgs::Estimate>(EstimateTopic(index), data);
  control_out_ = rt_->MakeWriter<ftc_msgs::Control>(ControlTopic(index), data, 1);  // the plant lacks the last only
  for (const Neighbour& m : links().Union())
    est_in_.push_back(rt_->MakeReader<ftc_msgs::Estimate>(EstimateTopic(m.j), data));
  plant_in_ = rt_->MakeReader<ftc_msgs::PlantState>(PlantTopic(index), data);
  if (links().HearsLeader()) leader_in_ = rt_->MakeReader<ftc_msgs::LeaderState>(kLeaderTopic, data);
  std::string topics;
  for (const Neighbour& m : links().Union()) topics += EstimateTopic(m.j) + " ";
  topics += PlantTopic(index) + (leader_in_ ? std::string(" ") + kLeaderTopic : "");
  spdlog::info("follower {}: subscribes to {}", index, topics);
  std::filesystem::create_directories(o.run_dir + "/records");
  record_ = std::make_unique<RecordWriter>(rt_->RecordPath(), RecordKind::kFollower, index, kFollowerFields * d_,
                                           s.Steps() + 1);
}

FollowerNode::~FollowerNode() {
  rt_->ShutdownOwnBus();
}

std::optional<int> FollowerNode::Match() {
  if (rt_->options().mode != Mode::kRealtime && rt_->options().MutesFollower(index_)) {
    rt_->Report(AgentState::kFailed, -1, "--mute-estimate needs --mode realtime");
    spdlog::error("follower {}: --mute-estimate needs --mode realtime (lock-step would wait for the estimate)", index_);
    return kExitFailed;
  }
  std::vector<Expectation> e;
  e.push_back({"estimate readers on " + EstimateTopic(index_), [this] { return est_out_->Matched(); }, listeners_});
  e.push_back({"the plant reading " + ControlTopic(index_), [this] { return control_out_->Matched(); }, 1});
  for (std::size_t n = 0; n < est_in_.size(); ++n) {
    Reader<ftc_msgs::Estimate>* r = est_in_[n].get();
    e.push_back({"neighbour " + std::to_string(links().Union()[n].j) + " on " + EstimateTopic(links().Union()[n].j),
                 [r] { return r->Matched(); }, 1});
  }
  e.push_back({"the plant on " + PlantTopic(index_), [this] { return plant_in_->Matched(); }, 1});
  if (leader_in_)
    e.push_back({"the leader on " + std::string(kLeaderTopic), [this] { return leader_in_->Matched(); }, 1});
  if (!rt_->WaitMatched(e)) return kExitFailed;
  return std::nullopt;
}

std::optional<int> FollowerNode::AwaitStart() {
  return bus::AwaitStart(*rt_, &t0_ns_);
}

int FollowerNode::Run() {
  if (auto code = Match()) return *code;
  if (auto code = AwaitStart()) return *code;
  return rt_->options().mode == Mode::kRealtime ? RunRealtime() : RunLockstep();
}

// Lock-step: LockstepDriver calls this on the follower's own thread (node.h).
bool FollowerNode::StepLockstep() {
  LockstepDriver& d = *lockstep_;
  LockstepState& r = ls_;
  const long long k = d.period();
  const double h = scenario_.Period();
  const int i = index_;
  {
    auto lock = rt_->bus().Lock();
    if (!LockstepReady(k)) return false;
    if (leader_in_) TakePeriod(*leader_in_, k, &r.leader);
    for (std::size_t n = 0; n < est_in_.size(); ++n) TakePeriod(*est_in_[n], k, &r.est[n]);
    TakePeriod(*plant_in_, k, &r.plant);
  }
  std::optional<std::string> bad;
  if (leader_in_) bad = Rejection(r.leader, 0, limits_);
  for (std::size_t n = 0; n < r.est.size() && !bad; ++n) bad = Rejection(r.est[n], links().Union()[n].j, limits_);
  if (!bad) bad = Rejection(r.plant, i, limits_);
  if (bad) {
    spdlog::error("follower {}: rejected input: {}", i, *bad);
    return d.Fail(k - 1, "rejected input: " + *bad);
  }
  // Each axis is the paper's scalar problem (docs/dimensions.md): the same step, axis by axis,
  // with that axis's gains and the graph in force at t_k (graph.schedule).
  const double t = static_cast<double>(k) * h;
  auto diverged = [&](double v) { return !std::isfinite(v) || std::fabs(v) > kDivergenceLimit; };
  auto where = [this](int a) { return d_ > 1 ? " on axis " + std::to_string(a + 1) : std::string(); };
  PerAxis<LeaderEstimate> next{};
  PerAxis<double> u{};
  double rec[kFollowerFields * kMaxDimension];
  for (int a = 0; a < d_; ++a) {
    const FollowerConfig& c = plans_[static_cast<std::size_t>(a)].At(k);
    for (std::size_t n = 0; n < r.est.size(); ++n) {
      const LeaderEstimate e = FromMsg(r.est[n], a);
      r.nb[n] = {c.neighbours[n].weight, e.xhat, e.vhat};
    }
    FollowerInput in;
    in.own = r.own[static_cast<std::size_t>(a)];
    in.neighbours = r.nb.data();
    in.neighbour_count = r.nb.size();
    if (leader_in_) in.leader = FromMsg(r.leader, a);
    in.plant = FromMsg(r.plant, a);
    const LeaderEstimate na = FollowerObserve(c, in, t, h);
    if (diverged(na.xhat) || diverged(na.vhat)) {
      // Never sent to the neighbours: they would reject it and blame this follower's topic.
      return d.Fail(k, "diverged at t = " + std::to_string(t) + " s (period " + std::to_string(k) + ")" + where(a) +
                           ": the estimate became " + std::to_string(na.xhat) + ", " + std::to_string(na.vhat));
    }
    const double ua = FollowerControl(c, in, na, t, h);
    FollowerFieldsOf(rec, a, in.plant, in.own, ua);
    next[static_cast<std::size_t>(a)] = na;
    u[static_cast<std::size_t>(a)] = ua;
  }
  if (!record_->Append(k, rec)) return d.Fail(k, "recording period " + std::to_string(k) + ": " + record_->error());
  for (int a = 0; a < d_; ++a) {
    if (diverged(u[static_cast<std::size_t>(a)])) {
      return d.Fail(k, "diverged at t = " + std::to_string(t) + " s (period " + std::to_string(k) + ")" + where(a) +
                           ": u = " + std::to_string(u[static_cast<std::size_t>(a)]));
    }
  }
  if (k == scenario_.Steps()) {
    d.SetPeriod(k + 1);
    return d.Done(k);
  }
  // The plant's round trip is the critical path, so the control goes out first.
  std::string why;
  if (!control_out_->Write(ToControlMsg(i, k, u.data(), d_, WallClockNs()), &why))
    return d.Fail(k, "publishing the control of period " + std::to_string(k) + ": " + why);
  if (!est_out_->Write(ToMsg(i, k + 1, next.data(), d_, WallClockNs()), &why))
    return d.Fail(k, "publishing the estimate of period " + std::to_string(k + 1) + ": " + why);
  r.own = next;
  d.SetPeriod(k + 1);
  return true;
}

bool FollowerNode::LockstepReady(long long k) const {
  if (leader_in_ && !HasPeriod(*leader_in_, k)) return false;
  for (const auto& r : est_in_) {
    if (!HasPeriod(*r, k)) return false;
  }
  return HasPeriod(*plant_in_, k);
}

std::string FollowerNode::LockstepMissing(long long k) const {
  std::string w;
  auto add = [&w](const std::string& what) { w += (w.empty() ? "" : ", ") + what; };
  if (leader_in_ && !HasPeriod(*leader_in_, k)) add("the leader");
  for (std::size_t n = 0; n < est_in_.size(); ++n) {
    if (!HasPeriod(*est_in_[n], k)) add("follower " + std::to_string(links().Union()[n].j));
  }
  if (!HasPeriod(*plant_in_, k)) add("the plant");
  return w;
}

PerAxis<LeaderEstimate> FollowerNode::InitialEstimates() const {
  PerAxis<LeaderEstimate> own{};
  for (int a = 0; a < d_; ++a) {
    const FollowerSpec& f = axes_[static_cast<std::size_t>(a)].followers[static_cast<std::size_t>(index_ - 1)];
    own[static_cast<std::size_t>(a)] = {f.xhat0, f.vhat0};
  }
  return own;
}

int FollowerNode::RunLockstep() {
  const int i = index_;
  LockstepState& r = ls_;
  r.own = InitialEstimates();
  r.nb.resize(links().Union().size());
  r.est.resize(links().Union().size());
  std::string why;
  if (!est_out_->Write(ToMsg(i, 0, r.own.data(), d_, WallClockNs()), &why)) {
    rt_->Finish(AgentState::kFailed, -1, "publishing the estimate of period 0: " + why);
    return kExitFailed;
  }
  lockstep_ = std::make_unique<LockstepDriver>(
      *rt_, [this] { return StepLockstep(); }, [this](long long k) { return LockstepReady(k); },
      [this](long long k) { return LockstepMissing(k); });
  return lockstep_->Run();
}

}  // namespace ftc::bus
