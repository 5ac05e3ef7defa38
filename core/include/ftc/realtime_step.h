#pragma once
// The real-time schedule and a real-time follower's period, shared by the real-time processes
// (dds/src/realtime_nodes.cc) and their prediction, `ftc simulate --network`
// (networked_simulator.h): one step, two drivers (docs/processes.md, "Real time").
//
// Schedule of period k, in fractions of h after t_k = t0 + k h:
//   plant       wakes 0.00, waits for every u_a(k-1) until 0.20, integrates [t_{k-1}, t_k], sends x(k)
//   leader      wakes 0.10, waits for x_0(k) until 0.50, sends its state of period k and u_0(k)
//   follower i  wakes 0.25 + 0.35 (i-1)/(N-1), waits for x_i(k), the leader and its neighbours
//               until 0.85, sends u_i(k) and its estimate of period k+1
// When every sample is on time this is exactly the sampled-data semantics of `ftc simulate`
// with period h (u(k) acts on [t_k, t_{k+1}]).

#include <algorithm>
#include <array>
#include <vector>

#include "ftc/agent.h"

namespace ftc::realtime {

constexpr double kPlantPhase = 0.0;
constexpr double kPlantWindow = 0.2;
constexpr double kLeaderPhase = 0.1;
constexpr double kLeaderWindow = 0.5;
constexpr double kFollowerFirst = 0.25;  ///< follower 1 wakes here, follower N at kFollowerLast
constexpr double kFollowerLast = 0.6;
constexpr double kFollowerWindow = 0.85;

/// Follower i's wake phase: followers wake one after another, not all at once on two cores.
inline double FollowerPhase(int i, int n) {
  return n <= 1 ? kFollowerFirst : kFollowerFirst + (kFollowerLast - kFollowerFirst) * (i - 1) / (n - 1);
}

/// Whether period k may use a held sample of period m, sent `sent_age_s` ago: not older than
/// --stale-after (`stale_s`) by its send stamp, nor by its period ((k - m) h: a sender that fell
/// behind sends fresh samples of old periods). A missing input is left out (docs/processes.md).
inline bool Usable(bool held, double sent_age_s, long long k, long long m, double h, double stale_s) {
  return held && sent_age_s <= stale_s && static_cast<double>(k - m) * h <= stale_s;
}

/// One input of a real-time follower as period k sees it: the newest sample of period <= k it
/// holds, and the acceleration observed over its last two samples (0 with fewer).
struct HeldInput {
  bool usable = false;  ///< held, and Usable
  long long step = 0;   ///< its period m
  PlantState value;     ///< (x, v) of a plant or leader sample, (xhat, vhat) of an estimate
  double acceleration = 0.0;
};

/// The acceleration an input shows over its last two samples: velocity v_prev at period m_prev,
/// v at period m > m_prev (HeldInput::acceleration; both drivers compute it here, so the
/// prediction of `ftc simulate --network` is the real-time run's, bit for bit).
inline double ObservedAcceleration(double v, long long m, double v_prev, long long m_prev, double h) {
  return (v - v_prev) / (static_cast<double>(m - m_prev) * h);
}

/// The largest control lead (--control-lead): the real-time readers keep 8 samples, and the plant
/// holds the controls of D + 1 periods.
constexpr int kMaxControlLead = 6;

/// The time a control computed at period k for period k + D has to reach the plant, in periods:
/// sent by the end of the follower's window (kFollowerWindow), taken by the plant at period
/// k + D + 1 until kPlantWindow, so (D + 1 + kPlantWindow - kFollowerWindow) h = (D + 0.35) h.
constexpr double kLeadMargin = 1.0 + kPlantWindow - kFollowerWindow;

/// `--control-lead auto`: the smallest D in [0, kMaxControlLead] whose time, (D + 0.35) h,
/// exceeds the largest one-way delay `max_delay_s` (a link model's delay + jitter), and
/// kMaxControlLead when none does. 0 without a delay.
inline int AutoControlLead(double max_delay_s, double h) {
  if (!(max_delay_s > 0.0)) return 0;
  for (int d = 0; d < kMaxControlLead; ++d)
    if ((d + kLeadMargin) * h > max_delay_s) return d;
  return kMaxControlLead;
}

/// The periods whose leader input u0(m) goes out at period k with control lead D = `lead`:
/// [k + D, k + D] (u0 is known ahead, so it reaches the plant in time), and at k = 0 also the
/// first D, [0, D]. Cut at the last period steps - 1. Empty when first > last.
struct PeriodRange {
  long long first = 0;
  long long last = -1;
};
inline PeriodRange LeaderInputPeriods(long long k, int lead, long long steps) {
  return {k == 0 ? 0 : k + lead, std::min(k + lead, steps - 1)};
}

/// The leader's acceleration as a follower's own observer shows it: the change of its own
/// velocity estimate over its last kWindow periods, (vh^k - vh^{k-W})/(W h), clamped to the
/// leader's input bound |u0| <= u0max. After the observer's convergence (Theorem 1, T_c1 +
/// T_c2) vh_i tracks v0 with a lag of a few periods, so this is u0 a few periods ago, and its
/// period-to-period chattering is averaged over W periods. A real-time follower carries a
/// neighbour's late estimate with it (LateAcceleration), and its own estimate across a control
/// lead: every estimate tends to the same leader, and the own one is on time every period,
/// where a neighbour's acceleration observed over its last two samples is not (two samples of
/// different lateness; measured with `ftc simulate --network`, 1 kHz, 1 ms +- 0.5 ms,
/// --control-lead 2, seeds 1-5: steady |v - v0| 0.0046-0.0047 this way, 0.0082-0.0124 with the
/// clamped observed acceleration and the estimate carried with its velocity only; the window
/// changed it by under 2 % between W = 2 and W = 32).
/// A value type the driver keeps beside the own estimate: Push each period's new vhat.
class OwnAcceleration {
 public:
  static constexpr int kWindow = 8;
  /// Starts the window at the initial estimate vhat_i(0).
  explicit OwnAcceleration(double vhat0 = 0.0) { Push(vhat0); }
  void Push(double vhat) {
    v_[static_cast<std::size_t>(next_)] = vhat;
    next_ = (next_ + 1) % (kWindow + 1);
    size_ = std::min(size_ + 1, kWindow + 1);
  }
  /// (newest - oldest) / (span h), clamped to +-u0max; 0 before the second Push.
  [[nodiscard]] double Value(double h, double u0max) const {
    if (size_ < 2) return 0.0;
    const int newest = (next_ + kWindow) % (kWindow + 1);
    const int oldest = (next_ + kWindow + 1 - size_) % (kWindow + 1);
    const double a = (v_[static_cast<std::size_t>(newest)] - v_[static_cast<std::size_t>(oldest)]) /
                     (static_cast<double>(size_ - 1) * h);
    return std::clamp(a, -u0max, u0max);
  }

 private:
  std::array<double, kWindow + 1> v_{};
  int next_ = 0;  ///< where the next Push writes
  int size_ = 0;  ///< entries held, <= kWindow + 1
};

struct FollowerPeriod {
  LeaderEstimate next;  ///< (xh, vh)^{k+1}
  double u = 0.0;       ///< u^{k+D} (0 without a usable plant sample)
  PlantState plant;     ///< the plant sample used, carried to t_k ({0, 0} without one)
  /// Whether the leader reached the observer this period: a usable leader sample with b_i > 0
  /// or a usable estimate of a neighbour with a_ij > 0 in the graph in force. Without either the
  /// follower is cut off, and its observer only carries its own estimate forward.
  bool heard = false;
};

/// Follower i's period k in real time. A sample of an earlier period m < k is carried to t_k
/// along the double integrator (PredictHeld): the leader's with its observed acceleration, a
/// neighbour's estimate with `own_acceleration` (OwnAcceleration::Value, LateAcceleration), the own plant
/// sample with the controls this follower applied since, applied_u[m..k-1] (CarryOwnPlant).
/// A neighbour that is not usable is left out of the sums; without a usable leader sample the
/// period runs with b_i = 0; without a usable plant sample u = 0. On time, the samples are
/// used as they are, bit for bit. `leader` is null when b_i = 0; `neighbours` follows
/// c.neighbours; `scratch` is reused storage.
///
/// Control lead D = `lead` >= 0 (ftc run --control-lead): the control computed at period k is
/// u(k + D), the one the plant applies over [t_{k+D}, t_{k+D+1}], so that it reaches the plant
/// in time over a network whose one-way delay is up to about (D + 0.35) h. It is computed from
/// the plant sample carried to t_{k+D} with the controls already planned, applied_u[m..k+D-1],
/// and the new estimate carried D - 1 and D periods ahead with `own_acceleration`. D = 0 is
/// u(k) as above, bit for bit.
/// applied_u must hold k + D + 1 entries.
FollowerPeriod RealtimeFollowerStep(const FollowerConfig& c, const LeaderEstimate& own, const HeldInput& plant,
                                    const HeldInput* leader, const HeldInput* neighbours, const double* applied_u,
                                    long long k, double h, int substeps, double own_acceleration,
                                    std::vector<NeighbourEstimate>& scratch, int lead = 0);

}  // namespace ftc::realtime
