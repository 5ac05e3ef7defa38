#pragma once
// `ftc verify --search`: the adversarial part of issue 15. For one protocol and one settling
// time, a derivative-free global optimiser (NLopt's CRS2 with local mutation, then a Subplex
// polish) maximises the settling time over the initial states, from the Monte-Carlo's worst
// sample. Each state is x = sign(z) 10^(lo + (hi - lo) |z|), z in [-1, 1]: the sampling's own
// log-uniform space, so the search covers the same magnitudes. The disturbances stay those of
// the starting sample. Each evaluation is one lane of the batched engine (Euler, then the
// implicit scheme if Euler diverges), over a horizon cut to 1.25 bounds: a settling time
// within it is the full run's (the trajectory up to it is the same), one beyond it is
// reported as the cut horizon, which already exceeds the bound.

#include <cstdint>

#include "ftc/batch.h"
#include "ftc/design.h"
#include "ftc/scenario.h"
#include "ftc/verify.h"

namespace ftc {

struct SearchResult {
  double start_value = 0.0;  ///< the starting sample's settling time (cut horizon)
  double worst = 0.0;        ///< the largest settling time found, at the full horizon
  bool settled = true;       ///< false: the worst start does not settle within the horizon
  LaneStart start;           ///< where
  Scheme scheme = Scheme::kEuler;
  int evaluations = 0;
};

/// Searches from `from` for the start that maximises metric m's settling time, in at most
/// `evaluations` runs. Deterministic for a given seed.
SearchResult SearchWorst(const Scenario& s, const Design& d, const GraphModel& g, const SampleDistribution& dist,
                         Metric m, const LaneStart& from, int evaluations, std::uint64_t seed);

}  // namespace ftc
