// One double integrator x'' = u under ftc's fixed-time sliding-mode controller (Theorem 4,
// eqs. (34)-(35)) tracking the origin, from x = 3 m at rest: the construction bounds the
// reaching-then-sliding time by That_c2 + sqrt(2) That_c1 = 2.414 s (docs/paper-notes.md,
// item 5). Exits 0 when |x|, |v| < 1e-2 at t = 3 s (Euler at dt = 1e-5 chatters at about
// 1e-4, so 1e-2 is far beyond rounding yet far below the start of 3 m).
#include <cmath>
#include <cstdio>

#include "ftc/controller.h"

int main() {
  const ftc::PqkParams rho2{0.25, 4.0, 1.5, 3.0, 0.5};
  const ftc::ControllerGains c = ftc::MakeControllerGains(0.25, 4.0, rho2, 1.0, 1.0, 0.0);
  double x = 3.0;
  double v = 0.0;
  const double dt = 1e-5;
  for (int k = 0; k < 300000; ++k) {
    const double u = ftc::ControlLaw(c, x, v, 1.0, 0.0);  // e_x = x, e_v = v: the target is 0
    x += dt * v;
    v += dt * u;
  }
  std::printf("x(3) = %.3g m, v(3) = %.3g m/s\n", x, v);
  return std::fabs(x) < 1e-2 && std::fabs(v) < 1e-2 ? 0 : 1;
}
