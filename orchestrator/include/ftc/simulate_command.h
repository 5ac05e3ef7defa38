#pragma once
#include <string>

#include "ftc/scenario.h"

namespace ftc {

/// `ftc simulate --network`: predict a real-time run over a modelled network.
struct NetworkOptions {
  std::string model;            ///< link model spec (ParseLinkModel); empty: the sampled-data simulation
  double stale_after_s = 0.05;  ///< as ftc run's --stale-after
  int control_lead = 0;         ///< as ftc run's --control-lead
};

/// `ftc simulate`: in-process run, writes trajectory.csv and summary.json. Returns the exit
/// code: 0 completed, 3 stopped early (divergence, signal) with partial results written.
/// With net.model, the real-time schedule over that network (networked_simulator.h).
int RunSimulate(const Scenario& s, const std::string& out_dir, bool quiet, std::string* used_dir = nullptr,
                const NetworkOptions& net = {});
}  // namespace ftc
