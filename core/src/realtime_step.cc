#include "ftc/realtime_step.h"

namespace ftc::realtime {

FollowerPeriod RealtimeFollowerStep(const FollowerConfig& c, const LeaderEstimate& own, const HeldInput& plant,
                                    const HeldInput* leader, const HeldInput* neighbours, const double* applied_u,
                                    long long k, double h, int substeps, double own_acceleration,
                                    std::vector<NeighbourEstimate>& scratch, int lead) {
  auto lag = [&](long long m) { return static_cast<double>(k - m) * h; };
  // Every estimate, a neighbour's late one and the own one across a control lead, is carried
  // with the same acceleration; a neighbour's observed one is not used (LateAcceleration).
  const double estimate_a = LateAcceleration(LateInput::kNeighbourEstimate, 0.0, own_acceleration, c.u0max);
  scratch.clear();
  for (std::size_t n = 0; n < c.neighbours.size(); ++n) {
    const HeldInput& e = neighbours[n];
    if (!e.usable) continue;
    const PlantState p = PredictHeld(e.value, estimate_a, lag(e.step));
    scratch.push_back({c.neighbours[n].weight, p.x, p.v});
  }
  FollowerPeriod out;
  for (const NeighbourEstimate& e : scratch) out.heard = out.heard || e.weight > 0.0;
  FollowerInput in;
  in.own = own;
  in.neighbours = scratch.data();
  in.neighbour_count = scratch.size();
  const bool leader_ok = leader != nullptr && leader->usable;
  if (leader_ok)
    in.leader = PredictHeld(leader->value,
                            LateAcceleration(LateInput::kLeader, leader->acceleration, own_acceleration, c.u0max),
                            lag(leader->step));
  const FollowerConfig* cfg = &c;
  FollowerConfig unlinked;  // b_i = 0 for this period only (copied only when the leader is missing)
  if (!leader_ok && c.b > 0.0) {
    unlinked = c;
    unlinked.b = 0.0;
    cfg = &unlinked;
  }
  out.heard = out.heard || (leader_ok && c.b > 0.0);
  const double t = static_cast<double>(k) * h;
  out.next = FollowerObserve(*cfg, in, t, h);
  if (!plant.usable) return out;
  in.plant = CarryOwnPlant(plant.value, &applied_u[plant.step], plant.step, k, h, substeps);
  out.plant = in.plant;
  if (lead <= 0) {
    out.u = FollowerControl(*cfg, in, out.next, t, h);
    return out;
  }
  // u(k + D) from the state the plant will have at t_{k+D} and the estimate carried there.
  const long long j = k + lead;
  in.plant = CarryOwnPlant(in.plant, &applied_u[k], k, j, h, substeps);
  // The new estimate carried with the leader's acceleration as its own observer shows it
  // (OwnAcceleration): to t_{j-1} as the own estimate, to t_j as the reference of C-ff.
  const PlantState at_j = PredictHeld({out.next.xhat, out.next.vhat}, estimate_a, static_cast<double>(lead - 1) * h);
  const PlantState after_j = PredictHeld({out.next.xhat, out.next.vhat}, estimate_a, static_cast<double>(lead) * h);
  in.own = {at_j.x, at_j.v};
  out.u = FollowerControl(*cfg, in, {after_j.x, after_j.v}, static_cast<double>(j) * h, h);
  return out;
}

}  // namespace ftc::realtime
