// Gains of the paper's example (Section 6) shared by the core tests.
#pragma once

#include "ftc/controller.h"

namespace ftc::test {

/// The controller of Theorem 4 with the example's gains:
/// alpha1 = 0.25, beta1 = 4, Psi2 = (0.25 a^1.5 + 4 a^3)^(1/2), That_c1 = That_c2 = 1 s, zeta = 5.
inline ControllerGains PaperController() {
  return MakeControllerGains(0.25, 4.0, {0.25, 4.0, 1.5, 3.0, 0.5}, 1.0, 1.0, 5.0);
}

}  // namespace ftc::test
