#pragma once
// Distributed fixed-time observer of the leader state (Section 4.1 and Section 5).
//
// Follower i knows its own estimate (xh_i, vh_i), its neighbours' estimates (xh_j, vh_j) with
// weights a_ij, and, if b_i > 0, the leader state (x0, v0). With
//
//   D  = sum_j a_ij + b_i,   Sx = sum_j a_ij xh_j + b_i x0,   Sv = sum_j a_ij vh_j + b_i v0,
//   e1 = Sx - D xh_i = sum_j a_ij (xh_j - xh_i) + b_i (x0 - xh_i),      e2 likewise with v,
//
// the observer (eq. (12) with the sign of docs/paper-notes.md item 1 fixed, i.e. the
// stable compact form eq. (15), and eq. (45) for rho != 1) is
//
//   xh_i' = vh_i + kappa_x [rho2 Psi(|e1|) + zeta_x] sign(e1)
//   vh_i' =        kappa_v [rho1 Psi(|e2|) + zeta_v] sign(e2)
//
// with Psi(a) = (alpha a^p + beta a^q)^k. (In eq. (45) the constant term is
// rho zeta_hat = rho (zeta / rho) = zeta.) The autonomous protocol is rho1 = rho2 = 1.

#include <cstddef>

#include "ftc/power.h"
#include "ftc/resolvent.h"

namespace ftc {

struct ObserverGains {
  Psi psi;               ///< Psi(a) = (alpha a^p + beta a^q)^k
  double kappa_x = 1.0;  ///< position gain kappa_x (Theorem 3), 1/s
  double kappa_v = 1.0;  ///< velocity gain kappa_v, 1/s
  double zeta_x = 0.0;   ///< zeta_x >= 0
  double zeta_v = 0.0;   ///< zeta_v, kappa_v zeta_v >= u0max
};

/// A follower's estimate of the leader state.
struct LeaderEstimate {
  double xhat = 0.0;  ///< m
  double vhat = 0.0;  ///< m/s
};

/// A neighbour's estimate as follower i receives it, with the edge weight a_ij.
struct NeighbourEstimate {
  double weight = 1.0;
  double xhat = 0.0;
  double vhat = 0.0;
};

/// D, Sx, Sv of the header comment.
struct LocalSums {
  double d = 0.0;
  double sx = 0.0;
  double sv = 0.0;
};

/// Sums over the neighbours in the order given (callers pass ascending j, so every driver
/// adds in the same order and gets the same bits), then the leader term if b > 0.
LocalSums ComputeLocalSums(const NeighbourEstimate* neighbours, std::size_t count, double b, double x0, double v0);

/// Right-hand side (xh', vh') of the observer at the given sums, own estimate and gains.
LeaderEstimate ObserverRate(const ObserverGains& g, const LocalSums& s, const LeaderEstimate& own, double rho1,
                            double rho2);

/// Forward-Euler step of length h (the paper's discretization, scheme A of
/// docs/sampled-data.md): own + h * ObserverRate(...).
LeaderEstimate ObserverStepEuler(const ObserverGains& g, const LocalSums& s, const LeaderEstimate& own, double rho1,
                                 double rho2, double h);

/// Locally implicit step (observer B*, docs/sampled-data.md, "Observer"): backward Euler in the
/// agent's own estimate, neighbours' positions predicted to t+h with their velocities:
///   r_v = Sv - D vh;  w_v = Res(r_v; h kv D rho1, h kv D zeta_v);  vh+ = vh + (r_v - w_v)/D
///   r_x = (Sx + h Sv) - D xh - h D vh+;  w_x = Res(r_x; h kx D rho2, h kx D zeta_x);
///   xh+ = xh + h vh+ + (r_x - w_x)/D.
LeaderEstimate ObserverStepImplicit(const ObserverGains& g, const LocalSums& s, const LeaderEstimate& own, double rho1,
                                    double rho2, double h);

}  // namespace ftc
