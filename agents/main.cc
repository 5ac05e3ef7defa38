// ftc-agents: several agents in one process on one participant (an agent host, agent_host.h):
// `ftc-agents --agents 3,4,7` runs followers 3, 4 and 7; `leader` and `plant` may join. Started
// by `ftc run --agents-per-process K`; docs/processes.md, "Agent hosts", to start it by hand.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "ftc/dds/agent_host.h"
#include "ftc/logging.h"

namespace {

int Main(int argc, char** argv) {
  if (const std::string bad = ftc::InitLogging("ftc-agents"); !bad.empty()) {
    spdlog::error("ftc-agents: {}", bad);
    return 2;
  }
  CLI::App app{"ftc-agents: several agents in one process"};
  ftc::bus::NodeOptions options;
  std::string list;
  ftc::bus::AddNodeOptions(app, options);
  app.add_option("--agents", list, "the agents: follower indices, ranges i-j, leader, plant (3,4,7 or leader,1-5)")
      ->required();
  CLI11_PARSE(app, argc, argv);
  ftc::ApplyLogOptions(options.log);
  ftc::InstallStopHandlers();
  try {
    const ftc::Scenario scenario = ftc::bus::LoadRunScenario(options);
    std::vector<int> agents;
    try {
      agents = ftc::bus::ParseAgentList(list, scenario.n());
    } catch (const std::invalid_argument& e) {
      spdlog::error("ftc-agents: --agents {}", e.what());
      return 2;
    }
    return ftc::bus::RunAgentHost(options, scenario, agents);
  } catch (const std::exception& e) {
    spdlog::error("ftc-agents --agents {}: {}", list, e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  return ftc::GuardedMain("ftc-agents", [&] { return Main(argc, argv); });
}
