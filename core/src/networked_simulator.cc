#include "ftc/networked_simulator.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "ftc/agent.h"
#include "ftc/realtime_step.h"

namespace ftc {

namespace {

constexpr double kNever = std::numeric_limits<double>::infinity();

/// One sample on one link: its period m, when it was sent and when it arrives [s].
struct Sample {
  long long m = 0;
  double sent = 0.0;
  double arrives = 0.0;
  PlantState value;  ///< a state or an estimate
  double u = 0.0;    ///< a control
};

/// One input of one receiver: the samples on their way or arrived and not yet taken, and
/// the newest taken (held) with the one before it, as the processes' RealtimeInput.
struct Link {
  std::uint64_t stream = 0;
  std::vector<Sample> queue;
  bool held_valid = false;
  Sample held;
  bool previous_valid = false;
  Sample previous;

  /// When a sample of period >= k is there: -inf when one is held, +inf when none is coming.
  [[nodiscard]] double FreshAt(long long k) const {
    if (held_valid && held.m >= k) return -kNever;
    double at = kNever;
    for (const Sample& x : queue) {
      if (x.m >= k) at = std::min(at, x.arrives);
    }
    return at;
  }
  /// When the sample of period k itself is there (RealtimeInput::Arrived: the plant's controls,
  /// which a later period's control does not replace): -inf when it is held.
  [[nodiscard]] double ArrivedAt(long long k) const {
    if (held_valid && held.m == k) return -kNever;
    double at = kNever;
    for (const Sample& x : queue) {
      if (x.m == k) at = std::min(at, x.arrives);
    }
    return at;
  }
  /// Holds the newest sample of period <= k that has arrived by `now`; later ones stay queued.
  void Take(long long k, double now) {
    bool found = false;
    Sample best;
    auto taken = [&](const Sample& x) { return x.m <= k && x.arrives <= now; };
    for (const Sample& x : queue) {
      if (taken(x) && (!found || x.m >= best.m)) {
        best = x;
        found = true;
      }
    }
    queue.erase(std::remove_if(queue.begin(), queue.end(), taken), queue.end());
    if (!found || (held_valid && best.m < held.m)) return;
    if (held_valid && held.m < best.m) {
      previous = held;
      previous_valid = true;
    }
    held = best;
    held_valid = true;
  }
};

/// A link's stream of draws: one per (sender, receiver, kind of sample).
std::uint64_t StreamOf(int from, int to, int kind) {
  return SplitMix64((static_cast<std::uint64_t>(from) << 40) ^ (static_cast<std::uint64_t>(to) << 8) ^
                    static_cast<std::uint64_t>(kind));
}
enum Kind { kPlantSample = 1, kLeaderSample = 2, kControl = 3, kEstimate = 4 };

class Network {
 public:
  Network(const LinkModel& m, double h, double stale_s) : model_(m), h_(h), stale_s_(stale_s) {}

  void Send(Link& l, Sample x) {
    ++tally_.sent;
    const auto index = static_cast<std::uint64_t>(x.m + 1);  // period -1 sends the first estimates
    if (Lost(model_, l.stream, index)) {
      ++tally_.lost;
      return;
    }
    x.arrives = x.sent + Delay(model_, l.stream, index);
    // Samples sent before x that arrive after it are dropped on arrival (NetworkTally::overtaken):
    // none of them has been taken, since a take at `now` comes after every send before `now`.
    const auto before = l.queue.size();
    l.queue.erase(
        std::remove_if(l.queue.begin(), l.queue.end(), [&](const Sample& y) { return y.arrives > x.arrives; }),
        l.queue.end());
    tally_.overtaken += static_cast<long long>(before - l.queue.size());
    l.queue.push_back(x);
  }
  /// The instant a process that wakes at `wake` and waits until `end` takes its inputs.
  static double TakeTime(double wake, double end, double fresh_at) { return std::max(wake, std::min(end, fresh_at)); }
  /// Core's view of a held input for period k at `now` (realtime::Usable), counted.
  realtime::HeldInput Held(const Link& l, long long k, double now) {
    realtime::HeldInput in;
    in.usable = realtime::Usable(l.held_valid, now - l.held.sent, k, l.held.m, h_, stale_s_);
    if (!in.usable) {
      ++tally_.missing;
      return in;
    }
    if (l.held.m < k) ++tally_.late;
    in.step = l.held.m;
    in.value = l.held.value;
    if (l.previous_valid)
      in.acceleration = realtime::ObservedAcceleration(l.held.value.v, l.held.m, l.previous.value.v, l.previous.m, h_);
    return in;
  }
  void CountCutOff() { ++tally_.cut_off; }
  [[nodiscard]] const NetworkTally& tally() const { return tally_; }

 private:
  LinkModel model_;
  double h_;
  double stale_s_;
  NetworkTally tally_;
};

}  // namespace

NetworkedResult SimulateNetworked(const Scenario& s, const Design& d, const GraphModel& g, const LinkModel& net,
                                  const RealtimeOptions& o, StepSink& sink, const std::function<bool()>& should_stop) {
  namespace rt = realtime;
  const int n = g.n;
  const auto nn = static_cast<std::size_t>(n);
  const double h = s.Period();
  const int substeps = s.SubSteps();
  const long long steps = s.Steps();
  const int lead = std::max(0, o.control_lead);
  Network network(net, h, o.stale_after_s);
  std::vector<FollowerPlan> plans;  // per follower, its configuration per phase of the schedule
  const std::vector<GraphModel> models = ScheduleModels(s, g);
  for (int i = 1; i <= n; ++i) plans.push_back(MakeFollowerPlan(s, d, models, i));
  // Links, by receiver: the plant's controls (from agent a), the leader's plant sample, each
  // follower's plant sample, leader sample and neighbours' estimates (in its neighbour order).
  std::vector<Link> control(nn + 1);
  for (int a = 0; a <= n; ++a) control[static_cast<std::size_t>(a)].stream = StreamOf(a, n + 1, kControl);
  Link leader_plant;
  leader_plant.stream = StreamOf(n + 1, 0, kPlantSample);
  std::vector<Link> plant_in(nn), leader_in(nn);
  std::vector<std::vector<Link>> est_in(nn);
  for (int i = 1; i <= n; ++i) {
    const auto ii = static_cast<std::size_t>(i - 1);
    plant_in[ii].stream = StreamOf(n + 1, i, kPlantSample);
    leader_in[ii].stream = StreamOf(0, i, kLeaderSample);
    for (const Neighbour& m : plans[ii].Union()) {
      est_in[ii].emplace_back();
      est_in[ii].back().stream = StreamOf(m.j, i, kEstimate);
    }
  }
  // Where follower j's estimate goes: (receiver i, its slot) for every i that has j as neighbour.
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> readers_of(nn);
  for (std::size_t i = 0; i < nn; ++i) {
    for (std::size_t slot = 0; slot < plans[i].Union().size(); ++slot)
      readers_of[static_cast<std::size_t>(plans[i].Union()[slot].j - 1)].push_back({i, slot});
  }
  auto send_estimate = [&](std::size_t j, long long m, LeaderEstimate e, double at) {
    for (const auto& [i, slot] : readers_of[j]) network.Send(est_in[i][slot], {m, at, 0.0, {e.xhat, e.vhat}, 0.0});
  };

  std::vector<PlantState> state(nn + 1);  // the plant's true states: leader, then followers
  state[0] = {s.leader.x0, s.leader.v0};
  std::vector<LeaderEstimate> own(nn);
  std::vector<rt::OwnAcceleration> own_a(nn);
  for (std::size_t i = 0; i < nn; ++i) {
    own_a[i] = rt::OwnAcceleration(s.followers[i].vhat0);
    state[i + 1] = {s.followers[i].x0, s.followers[i].v0};
    own[i] = {s.followers[i].xhat0, s.followers[i].vhat0};
    send_estimate(i, 0, own[i], (-1.0 + rt::FollowerPhase(static_cast<int>(i) + 1, n)) * h);
  }
  // u_i(m) the plant applies over [t_m, t_{m+1}] as follower i planned it, m <= k + D.
  std::vector<std::vector<double>> applied_u(nn, std::vector<double>(static_cast<std::size_t>(steps + lead) + 1, 0.0));
  std::vector<double> x(nn), v(nn), xh(nn), vh(nn), u(nn);
  std::vector<rt::HeldInput> held_est;
  std::vector<NeighbourEstimate> scratch;
  NetworkedResult result;
  for (long long k = 0; k <= steps; ++k) {
    const double tk = static_cast<double>(k) * h;
    // The plant: integrates [t_{k-1}, t_k] under the controls of period k-1 it holds, sends x(k).
    double sent = tk + rt::kPlantPhase * h;
    if (k > 0) {
      double fresh = -kNever;
      for (const Link& c : control) fresh = std::max(fresh, c.ArrivedAt(k - 1));
      sent = Network::TakeTime(sent, tk + rt::kPlantWindow * h, fresh);
      for (std::size_t a = 0; a <= nn; ++a) {
        control[a].Take(k - 1, sent);
        const rt::HeldInput c = network.Held(control[a], k - 1, sent);
        const double ua = c.usable ? control[a].held.u : 0.0;
        const Signal* disturbance = a == 0 ? nullptr : &s.followers[a - 1].disturbance;
        state[a] = PlantAdvance(state[a], ua, disturbance, static_cast<double>(k - 1) * h, h, substeps);
      }
    }
    network.Send(leader_plant, {k, sent, 0.0, state[0], 0.0});
    for (std::size_t i = 0; i < nn; ++i) network.Send(plant_in[i], {k, sent, 0.0, state[i + 1], 0.0});
    // The leader: its state of period k from the plant's sample, carried if late; sends it and u0(k).
    const double lt = Network::TakeTime(tk + rt::kLeaderPhase * h, tk + rt::kLeaderWindow * h, leader_plant.FreshAt(k));
    leader_plant.Take(k, lt);
    (void)network.Held(leader_plant, k, lt);  // counted; the leader carries whatever it holds
    const PlantState x0 = leader_plant.held_valid ? AdvanceLeader(s, leader_plant.held.value, leader_plant.held.m, k)
                                                  : AdvanceLeader(s, {s.leader.x0, s.leader.v0}, 0, k);
    const double u0 = LeaderInput(s, tk);
    for (std::size_t i = 0; i < nn; ++i) {
      if (plans[i].HearsLeader()) network.Send(leader_in[i], {k, lt, 0.0, x0, 0.0});
    }
    // u0 is known ahead: it goes out D periods early, and the first D at period 0.
    const rt::PeriodRange ahead = rt::LeaderInputPeriods(k, lead, steps);
    for (long long m = ahead.first; m <= ahead.last; ++m)
      network.Send(control[0], {m, lt, 0.0, {}, LeaderInput(s, static_cast<double>(m) * h)});
    // The followers, in the order of their phases.
    for (std::size_t i = 0; i < nn; ++i) {
      const FollowerConfig& c = plans[i].At(k);
      const bool linked = plans[i].HearsLeader();
      double fresh = plant_in[i].FreshAt(k);
      if (linked) fresh = std::max(fresh, leader_in[i].FreshAt(k));
      for (const Link& e : est_in[i]) fresh = std::max(fresh, e.FreshAt(k));
      const double phase = rt::FollowerPhase(static_cast<int>(i) + 1, n);
      const double ft = Network::TakeTime(tk + phase * h, tk + rt::kFollowerWindow * h, fresh);
      plant_in[i].Take(k, ft);
      if (linked) leader_in[i].Take(k, ft);
      for (Link& e : est_in[i]) e.Take(k, ft);
      const rt::HeldInput p = network.Held(plant_in[i], k, ft);
      const rt::HeldInput l = linked ? network.Held(leader_in[i], k, ft) : rt::HeldInput{};
      held_est.clear();
      for (const Link& e : est_in[i]) held_est.push_back(network.Held(e, k, ft));
      const rt::FollowerPeriod out =
          rt::RealtimeFollowerStep(c, own[i], p, linked ? &l : nullptr, held_est.data(), applied_u[i].data(), k, h,
                                   substeps, own_a[i].Value(h, c.u0max), scratch, lead);
      if (!out.heard) network.CountCutOff();
      applied_u[i][static_cast<std::size_t>(k + lead)] = out.u;
      xh[i] = own[i].xhat;
      vh[i] = own[i].vhat;
      u[i] = applied_u[i][static_cast<std::size_t>(k)];
      if (k + lead < steps) network.Send(control[i + 1], {k + lead, ft, 0.0, {}, out.u});
      if (k < steps) send_estimate(i, k + 1, out.next, ft);
      own[i] = out.next;
      own_a[i].Push(out.next.vhat);
    }
    for (std::size_t i = 0; i < nn; ++i) {
      x[i] = state[i + 1].x;
      v[i] = state[i + 1].v;
    }
    const StepRecord r{k, tk, state[0].x, state[0].v, u0, n, x.data(), v.data(), xh.data(), vh.data(), u.data()};
    if (auto why = FindDivergence(r)) {
      result.run.stop_reason = *why;
      result.tally = network.tally();
      return result;
    }
    sink.OnStep(r);
    ++result.run.periods;
    if (should_stop && (k & 1023) == 0 && should_stop()) {
      result.run.stop_reason = "stopped by signal at t = " + std::to_string(tk) + " s";
      result.tally = network.tally();
      return result;
    }
  }
  result.run.completed = true;
  result.tally = network.tally();
  return result;
}

NetworkedResult SimulateNetworkedAxes(const Scenario& s, const std::vector<Design>& designs, const GraphModel& g,
                                      const LinkModel& net, const RealtimeOptions& o, AxesSink& sink,
                                      const std::function<bool()>& should_stop) {
  const auto d = static_cast<std::size_t>(s.dimension());
  /// Holds one axis's records: a StepRecord points into its simulator's buffers, so the
  /// followers' values are copied, five per follower and period (x, v, xhat, vhat, u).
  struct Hold : StepSink {
    std::vector<StepRecord> records;
    std::vector<double> values;
    void OnStep(const StepRecord& r) override {
      records.push_back(r);
      for (const double* column : {r.x, r.v, r.xhat, r.vhat, r.u}) values.insert(values.end(), column, column + r.n);
    }
    /// Period k's record, pointing into `values`.
    [[nodiscard]] StepRecord At(std::size_t k) const {
      StepRecord r = records.at(k);
      const double* base = values.data() + 5 * k * static_cast<std::size_t>(r.n);
      const auto n = static_cast<std::size_t>(r.n);
      r.x = base;
      r.v = base + n;
      r.xhat = base + 2 * n;
      r.vhat = base + 3 * n;
      r.u = base + 4 * n;
      return r;
    }
  };
  /// Hands period k of every axis to `sink` as the last axis steps it.
  struct Combine : StepSink {
    std::vector<Hold>* held = nullptr;
    AxesSink* out = nullptr;
    std::vector<StepRecord> row;
    std::size_t k = 0;
    void OnStep(const StepRecord& r) override {
      row.clear();
      for (const Hold& h : *held) row.push_back(h.At(k));
      row.push_back(r);
      ++k;
      out->OnStep(row);
    }
  };
  std::vector<Hold> held(d - 1);
  for (std::size_t a = 0; a + 1 < d; ++a) {
    const NetworkedResult r =
        SimulateNetworked(AxisScenario(s, static_cast<int>(a)), designs[a], g, net, o, held[a], should_stop);
    if (!r.run.completed) return {SimulationResult{false, r.run.stop_reason, 0}, r.tally};  // nothing written
  }
  Combine last;
  last.held = &held;
  last.out = &sink;
  return SimulateNetworked(AxisScenario(s, static_cast<int>(d - 1)), designs[d - 1], g, net, o, last, should_stop);
}

}  // namespace ftc
