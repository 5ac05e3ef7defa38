#include <spdlog/spdlog.h>

#include <mutex>

#include <algorithm>
#include <filesystem>

#include "ftc/dds/nodes.h"

namespace ftc::bus {

PlantNode::PlantNode(const NodeOptions& o, const Scenario& s, const SharedBus* shared) : scenario_(s) {
  const Qos data = o.mode == Mode::kRealtime ? Qos::kRealtime : Qos::kLockstep;
  rt_ = std::make_unique<NodeRuntime>(o, s.n() + 1, "plant", s.n() + 1, shared);
  for (int a = 0; a <= s.n(); ++a) {
    // Agent a waits for no state but the last: the plant advanced it on its last control.
    plant_out_.push_back(rt_->MakeWriter<ftc_msgs::PlantState>(PlantTopic(a), data, 1));
    control_in_.push_back(rt_->MakeReader<ftc_msgs::Control>(ControlTopic(a), data));
  }
  if (o.mode == Mode::kRealtime) {
    std::filesystem::create_directories(o.run_dir + "/records");
    record_ = std::make_unique<RecordWriter>(rt_->RecordPath(), RecordKind::kPlant, s.n() + 1, (2 + 2 * s.n()) * d_,
                                             s.Steps() + 1);
  }
}

PlantNode::~PlantNode() {
  rt_->ShutdownOwnBus();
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
  return rt_->options().mode == Mode::kRealtime ? RunRealtime() : RunLockstep();
}

namespace {
std::string Who(std::size_t a) {
  return a == 0 ? std::string("the leader") : "follower " + std::to_string(a);
}
}  // namespace

bool PlantNode::PublishState(std::size_t a, std::string* why) {
  return plant_out_[a]->Write(ToMsg(static_cast<int>(a), ls_.next[a], ls_.state[a].data(), d_, WallClockNs()), why);
}

PerAxis<PlantState> PlantNode::InitialState(std::size_t a) const {
  PerAxis<PlantState> x{};
  for (int j = 0; j < d_; ++j) {
    const Scenario& axis = axes_[static_cast<std::size_t>(j)];
    x[static_cast<std::size_t>(j)] = a == 0 ? PlantState{axis.leader.x0, axis.leader.v0}
                                            : PlantState{axis.followers[a - 1].x0, axis.followers[a - 1].v0};
  }
  return x;
}

void PlantNode::Advance(PerAxis<PlantState>& x, std::size_t a, const ftc_msgs::Control& u, double t) const {
  // Axis by axis (docs/dimensions.md): x_j' = v_j, v_j' = u_j + Delta_j(t), Delta_j axis j's disturbance.
  for (int j = 0; j < d_; ++j) {
    const auto ax = static_cast<std::size_t>(j);
    const Signal* disturbance = a == 0 ? nullptr : &axes_[ax].followers[a - 1].disturbance;
    x[ax] = PlantAdvance(x[ax], FromMsg(u, j), disturbance, t, scenario_.Period(), scenario_.SubSteps());
  }
}

void PlantNode::TakeArrivals() {
  LockstepState& r = ls_;
  r.look_at.clear();
  auto add = [&r](std::size_t a) {  // each agent once
    if (r.looking[a] != 0) return;
    r.looking[a] = 1;
    r.look_at.push_back(a);
  };
  for (std::size_t a : r.again) add(a);
  r.again.clear();
  for (std::size_t a : arrivals_.agents) {
    arrivals_.noted[a] = 0;
    add(a);
  }
  arrivals_.agents.clear();
  if (r.rescan) {  // every agent: one that was held by the window may advance now
    r.rescan = false;
    for (std::size_t a = 0; a < r.next.size(); ++a) add(a);
  }
  for (std::size_t a : r.look_at) r.looking[a] = 0;
}

void PlantNode::FindSlowest() {
  LockstepState& r = ls_;
  r.slowest = *std::min_element(r.next.begin(), r.next.end());
  r.at_slowest = static_cast<std::size_t>(std::count(r.next.begin(), r.next.end(), r.slowest));
}

bool PlantNode::LockstepReady() const {
  return !arrivals_.agents.empty() || !ls_.again.empty() || ls_.rescan;
}

// Lock-step: LockstepDriver calls this on the plant's own thread (node.h). The agents' plants
// are decoupled: agent a is advanced to k+1 as soon as its control of period k
// arrives (same PlantAdvance, same bits as the simulator). A step looks only at the agents
// whose control arrived (TakeArrivals), so a period costs O(N), not O(N^2) in the deliveries.
bool PlantNode::StepLockstep() {
  LockstepDriver& d = *lockstep_;
  LockstepState& r = ls_;
  const double h = scenario_.Period();
  const long long steps = scenario_.Steps();
  const long long slowest = r.slowest;
  auto can_advance = [&](std::size_t a) { return r.next[a] < steps && r.next[a] < slowest + kLockstepWindow; };
  bool any = false;
  {
    auto lock = rt_->bus().Lock();
    TakeArrivals();
    for (std::size_t a : r.look_at) {
      r.got[a] = can_advance(a) && TakePeriod(*control_in_[a], r.next[a], &r.u[a]);
      any = any || r.got[a];
    }
  }
  if (!any) return false;
  std::string why;
  for (std::size_t a : r.look_at) {
    if (!r.got[a]) continue;
    if (auto bad = Rejection(r.u[a], static_cast<int>(a), limits_))
      return d.Fail(slowest - 1, "rejected input: " + *bad);
    Advance(r.state[a], a, r.u[a], static_cast<double>(r.next[a]) * h);
    if (r.next[a]++ == r.slowest && --r.at_slowest == 0) {
      FindSlowest();
      r.rescan = true;
    }
    r.again.push_back(a);  // its control of the next period may be queued already
    if (!PublishState(a, &why)) {
      return d.Fail(r.next[a] - 1,
                    "publishing the state of " + Who(a) + " for period " + std::to_string(r.next[a]) + ": " + why);
    }
  }
  d.SetPeriod(r.slowest);
  return r.slowest < steps || d.Done(steps);
}

int PlantNode::RunLockstep() {
  const int n = scenario_.n();
  const auto na = static_cast<std::size_t>(n) + 1;
  LockstepState& r = ls_;
  r.state.assign(na, PerAxis<PlantState>{});
  r.next.assign(na, 0);
  r.u.assign(na, ftc_msgs::Control{});
  r.got.assign(na, false);
  r.looking.assign(na, 0);
  FindSlowest();
  arrivals_.noted.assign(na, 0);
  arrivals_.agents.reserve(na);
  for (std::size_t a = 0; a < na; ++a) r.state[a] = InitialState(a);
  std::string why;
  for (std::size_t a = 0; a < na; ++a) {
    if (!PublishState(a, &why)) {
      rt_->Finish(AgentState::kFailed, -1, "publishing the state of " + Who(a) + " for period 0: " + why);
      return kExitFailed;
    }
  }
  auto missing = [this](long long k) {
    std::string w;
    for (std::size_t a = 0; a < ls_.next.size(); ++a) {
      if (ls_.next[a] == k && !HasPeriod(*control_in_[a], k)) w += (w.empty() ? "" : ", ") + Who(a);
    }
    return w;
  };
  lockstep_ = std::make_unique<LockstepDriver>(
      *rt_, [this] { return StepLockstep(); }, [this](long long) { return LockstepReady(); }, missing);
  // Each control reader notes its agent as its sample is queued. Controls that came before are
  // found by the first step's rescan.
  control_notes_.resize(na);
  {
    auto lock = rt_->bus().Lock();
    for (std::size_t a = 0; a < na; ++a) {
      control_notes_[a] = [this, a] {
        if (arrivals_.noted[a] != 0) return;
        arrivals_.noted[a] = 1;
        arrivals_.agents.push_back(a);
      };
      control_in_[a]->SetArrivalNote(&control_notes_[a]);
    }
  }
  return lockstep_->Run();
}

}  // namespace ftc::bus
