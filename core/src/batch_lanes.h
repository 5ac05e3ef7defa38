#pragma once
// Private to the batched engine (batch.cc, batch_implicit.cc): the block of lanes, the
// problem's lane-independent part, and the lane loops both schemes share. Every loop runs the
// scalar law's operations in the scalar law's order (agent.cc, observer.cc, controller.cc),
// so that each lane rounds exactly as `Simulate` does.

#include <cmath>
#include <vector>

#include "ftc/agent.h"
#include "ftc/scenario.h"

namespace ftc::batch {

constexpr int kBlock = 64;  ///< lanes stepped together: a block's state stays in L1

/// The lane-independent part of the problem.
struct Problem {
  const Scenario* s = nullptr;
  int n = 0;
  double h = 0.0;
  int substeps = 1;
  long long steps = 0;
  std::vector<FollowerConfig> configs;
  std::vector<double> degree;  ///< D_i = sum_j a_ij + b_i, summed in ComputeLocalSums's order
  double tol_v = 0.0, tol_x = 0.0, tol_e = 0.0;
};

/// State of one block of lanes, agent-major: value[i * kBlock + l].
struct Block {
  int lanes = 0;
  std::vector<double> x, v, xh, vh, xh_next, vh_next, u, amp, quad;
  double x0[kBlock] = {}, v0[kBlock] = {};
  long long diverged[kBlock] = {};
  long long exceed_v[kBlock] = {}, exceed_x[kBlock] = {}, exceed_e[kBlock] = {};
};

// Loops over the lanes of a block, inlined into each target clone.

#define FTC_LANES _Pragma("GCC ivdep") for (int l = 0; l < kBlock; ++l)

[[gnu::always_inline]] inline double SignOf(double a) {
  return (a > 0.0) ? 1.0 : ((a < 0.0) ? -1.0 : 0.0);
}

/// out = a^e (Exponent::Apply) for lanes [g0, g0 + N): a whole block (N = kBlock) or a group.
template <int N>
[[gnu::always_inline]] inline void PowRange(const Exponent& e, const double* a, double* out, int g0) {
#define FTC_RANGE _Pragma("GCC ivdep") _Pragma("GCC unroll 1") for (int l = g0; l < g0 + N; ++l)
  switch (e.kind()) {
    case Exponent::Kind::kZero:
      FTC_RANGE out[l] = 1.0;
      return;
    case Exponent::Kind::kHalf:
      FTC_RANGE out[l] = std::sqrt(a[l]);
      return;
    case Exponent::Kind::kThreeQuarters:
      FTC_RANGE {
        const double r = std::sqrt(a[l]);
        out[l] = r * std::sqrt(r);
      }
      return;
    case Exponent::Kind::kOne:
      FTC_RANGE out[l] = a[l];
      return;
    case Exponent::Kind::kThreeHalves:
      FTC_RANGE out[l] = a[l] * std::sqrt(a[l]);
      return;
    case Exponent::Kind::kTwo:
      FTC_RANGE out[l] = a[l] * a[l];
      return;
    case Exponent::Kind::kThree:
      FTC_RANGE out[l] = a[l] * a[l] * a[l];
      return;
    case Exponent::Kind::kFour:
      FTC_RANGE {
        const double a2 = a[l] * a[l];
        out[l] = a2 * a2;
      }
      return;
    case Exponent::Kind::kInteger:  // Apply's products, in its order (out may not alias a)
      FTC_RANGE out[l] = a[l];
      for (int m = 1; m < e.integer(); ++m) FTC_RANGE out[l] *= a[l];
      return;
    case Exponent::Kind::kOneThird:
    case Exponent::Kind::kFourThirds:
    case Exponent::Kind::kGeneric:
      for (int l = g0; l < g0 + N; ++l) out[l] = e.Apply(a[l]);
      return;
  }
#undef FTC_RANGE
}

/// out = Psi(a) = (alpha a^p + beta a^q)^k (power.h) for lanes [g0, g0 + N); tmp is scratch.
template <int N>
[[gnu::always_inline]] inline void PsiRange(const Psi& psi, const double* a, double* out, double* tmp, int g0) {
  PowRange<N>(psi.p(), a, out, g0);
  PowRange<N>(psi.q(), a, tmp, g0);
  const double alpha = psi.alpha();
  const double beta = psi.beta();
  _Pragma("GCC ivdep") for (int l = g0; l < g0 + N; ++l) tmp[l] = alpha * out[l] + beta * tmp[l];
  PowRange<N>(psi.k(), tmp, out, g0);
}

[[gnu::always_inline]] inline void PowLanes(const Exponent& e, const double* a, double* out) {
  PowRange<kBlock>(e, a, out, 0);
}
[[gnu::always_inline]] inline void PsiLanes(const Psi& psi, const double* a, double* out, double* tmp) {
  PsiRange<kBlock>(psi, a, out, tmp, 0);
}

/// D, Sx, Sv of observer.h for follower i (ComputeLocalSums): the neighbours in ascending j,
/// then the leader term when b_i > 0.
[[gnu::always_inline]] inline void LocalSumsLanes(const FollowerConfig& c, const Block& b, double* sx, double* sv) {
  FTC_LANES sx[l] = 0.0;
  FTC_LANES sv[l] = 0.0;
  for (const Neighbour& m : c.neighbours) {
    const double w = m.weight;
    const double* xj = &b.xh[static_cast<std::size_t>(m.j - 1) * kBlock];
    const double* vj = &b.vh[static_cast<std::size_t>(m.j - 1) * kBlock];
    FTC_LANES sx[l] += w * xj[l];
    FTC_LANES sv[l] += w * vj[l];
  }
  if (c.b > 0.0) {
    const double bi = c.b;
    FTC_LANES sx[l] += bi * b.x0[l];
    FTC_LANES sv[l] += bi * b.v0[l];
  }
}

/// Observer B* and controller C-ff of follower i over the block's lanes: FollowerStep of
/// agent.cc with the implicit scheme, lane by lane in vector form (batch_implicit.cc).
void StepImplicitLanes(const Problem& p, const FollowerConfig& c, std::size_t i, Block& b, double t,
                       const GainSample& rho);

}  // namespace ftc::batch
