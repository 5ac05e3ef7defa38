// ftc-plant: integrates the double-integrator dynamics of the leader and every follower
// (with the scenario's disturbances) and publishes each agent's state to that agent.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "ftc/dds/nodes.h"
#include "ftc/logging.h"

namespace {

int Main(int argc, char** argv) {
  if (const std::string bad = ftc::InitLogging("ftc-plant"); !bad.empty()) {
    spdlog::error("ftc-plant: {}", bad);
    return 2;
  }
  CLI::App app{"ftc-plant: the plant simulator process"};
  ftc::bus::NodeOptions options;
  ftc::bus::AddNodeOptions(app, options);
  CLI11_PARSE(app, argc, argv);
  ftc::ApplyLogOptions(options.log);
  ftc::InstallStopHandlers();
  try {
    ftc::bus::PlantNode node(options, ftc::bus::LoadRunScenario(options));
    return node.Run();
  } catch (const std::exception& e) {
    spdlog::error("ftc-plant: {}", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  return ftc::GuardedMain("ftc-plant", [&] { return Main(argc, argv); });
}
