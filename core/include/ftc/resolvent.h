#pragma once
// The scalar resolvent used by the implicit (backward) discretization of the observer and of
// the controller's sliding surface (docs/sampled-data.md, "Resolvent").

#include "ftc/power.h"

namespace ftc {

/// ResolventPlan (power.h): how Resolvent parametrises its Newton iteration; every Psi has one.
inline const ResolventPlan& PlanResolvent(const Psi& psi) {
  return psi.plan();
}

/// Scalar resolvent of docs/sampled-data.md, "Resolvent": the unique w with
///   w + c_psi Psi(|w|) sign(w) + c_zeta Sgn(w)  contains  r,   Sgn(0) = [-1, 1].
/// Requires c_psi >= 0, c_zeta >= 0. Newton on g(t^m) - R (ResolventPlan), bracketed and
/// bisection-safeguarded.
double Resolvent(const Psi& psi, double r, double c_psi, double c_zeta);
double Resolvent(const ResolventPlan& plan, double r, double c_psi, double c_zeta);

}  // namespace ftc
