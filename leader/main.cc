// ftc-leader: generates u0(t) from the scenario and publishes the leader state to the
// followers with b_i > 0. Started by `ftc run`; see docs/processes.md to start it by hand.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "ftc/dds/nodes.h"
#include "ftc/logging.h"

namespace {

int Main(int argc, char** argv) {
  if (const std::string bad = ftc::InitLogging("ftc-leader"); !bad.empty()) {
    spdlog::error("ftc-leader: {}", bad);
    return 2;
  }
  CLI::App app{"ftc-leader: the leader agent process"};
  ftc::bus::NodeOptions options;
  ftc::bus::AddNodeOptions(app, options);
  CLI11_PARSE(app, argc, argv);
  ftc::ApplyLogOptions(options.log);
  ftc::InstallStopHandlers();
  try {
    ftc::bus::LeaderNode node(options, ftc::bus::LoadRunScenario(options));
    return node.Run();
  } catch (const std::exception& e) {
    spdlog::error("ftc-leader: {}", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  return ftc::GuardedMain("ftc-leader", [&] { return Main(argc, argv); });
}
