#include "ftc/realtime_step.h"

namespace ftc::realtime {

FollowerPeriod RealtimeFollowerStep(const FollowerConfig& c, const LeaderEstimate& own, const HeldInput& plant,
                                    const HeldInput* leader, const HeldInput* neighbours, const double* applied_u,
                                    long long k, double h, int substeps, std::vector<NeighbourEstimate>& scratch) {
  auto lag = [&](long long m) { return static_cast<double>(k - m) * h; };
  scratch.clear();
  for (std::size_t n = 0; n < c.neighbours.size(); ++n) {
    const HeldInput& e = neighbours[n];
    if (!e.usable) continue;
    const double a = LateAcceleration(LateInput::kNeighbourEstimate, e.acceleration, c.u0max);
    const PlantState p = PredictHeld(e.value, a, lag(e.step));
    scratch.push_back({c.neighbours[n].weight, p.x, p.v});
  }
  FollowerInput in;
  in.own = own;
  in.neighbours = scratch.data();
  in.neighbour_count = scratch.size();
  const bool leader_ok = leader != nullptr && leader->usable;
  if (leader_ok)
    in.leader = PredictHeld(leader->value, LateAcceleration(LateInput::kLeader, leader->acceleration, c.u0max),
                            lag(leader->step));
  const FollowerConfig* cfg = &c;
  FollowerConfig unlinked;  // b_i = 0 for this period only (copied only when the leader is missing)
  if (!leader_ok && c.b > 0.0) {
    unlinked = c;
    unlinked.b = 0.0;
    cfg = &unlinked;
  }
  const double t = static_cast<double>(k) * h;
  FollowerPeriod out;
  out.next = FollowerObserve(*cfg, in, t, h);
  if (plant.usable) {
    in.plant = CarryOwnPlant(plant.value, &applied_u[plant.step], plant.step, k, h, substeps);
    out.u = FollowerControl(*cfg, in, out.next, t, h);
  }
  out.plant = in.plant;
  return out;
}

}  // namespace ftc::realtime
