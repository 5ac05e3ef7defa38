// ftc-follower: one follower agent: the distributed observer and the tracking controller of
// its protocol, on its neighbours' estimates, the leader (if linked) and its plant state.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "ftc/dds/nodes.h"
#include "ftc/logging.h"

namespace {

int Main(int argc, char** argv) {
  if (const std::string bad = ftc::InitLogging("ftc-follower"); !bad.empty()) {
    spdlog::error("ftc-follower: {}", bad);
    return 2;
  }
  CLI::App app{"ftc-follower: one follower agent process"};
  ftc::bus::NodeOptions options;
  int index = 0;
  ftc::bus::AddNodeOptions(app, options);
  app.add_option("--agent", index, "follower index i, 1..N")->required()->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  ftc::ApplyLogOptions(options.log);
  ftc::InstallStopHandlers();
  try {
    const ftc::Scenario scenario = ftc::bus::LoadRunScenario(options);
    if (index > scenario.n()) {
      spdlog::error("ftc-follower: --agent {} is out of range: the scenario has N = {} followers", index, scenario.n());
      return 2;
    }
    ftc::bus::FollowerNode node(options, scenario, index);
    return node.Run();
  } catch (const std::exception& e) {
    spdlog::error("ftc-follower {}: {}", index, e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  return ftc::GuardedMain("ftc-follower", [&] { return Main(argc, argv); });
}
