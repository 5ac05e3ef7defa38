// ftc-inject: a hostile peer for tests. Joins a running run (domain and partition from
// <run-dir>/run.json) and, for every estimate follower --agent publishes for period k, races it
// with a forged estimate for period k+1 carrying --xhat (e.g. nan) or a forged --claim agent id.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "ftc/dds/bus.h"
#include "ftc/dds/translate.h"
#include "ftc/stop_signal.h"

int main(int argc, char** argv) {
  CLI::App app{"ftc-inject: forge estimates in a running run (tests only)"};
  std::string run_dir;
  int agent = 1;
  int claim = -1;
  std::string xhat = "nan";
  double seconds = 10.0;
  std::string mode = "lockstep";
  app.add_option("--run-dir", run_dir)->required();
  app.add_option("--agent", agent, "follower whose estimates are forged");
  app.add_option("--claim", claim, "agent id written into the forged sample (default: --agent)");
  app.add_option("--xhat", xhat, "forged xhat (number or nan)");
  app.add_option("--seconds", seconds, "how long to keep forging");
  app.add_option("--mode", mode, "QoS of the run: lockstep (reliable) or realtime (best effort)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  CLI11_PARSE(app, argc, argv);
  ftc::InstallStopHandlers();  // SIGTERM ends the forging; the count is still printed
  std::ifstream in(run_dir + "/run.json");
  const auto run = nlohmann::json::parse(in);
  ftc::bus::BusOptions o;
  o.domain = run["domain"].get<int>();
  o.partition = run["partition"].get<std::string>();
  o.name = "injector";
  ftc::bus::Bus bus(o);
  const auto qos = mode == "realtime" ? ftc::bus::Qos::kRealtime : ftc::bus::Qos::kLockstep;
  auto reader = bus.MakeReader<ftc_msgs::Estimate>(ftc::bus::EstimateTopic(agent), qos);
  auto writer = bus.MakeWriter<ftc_msgs::Estimate>(ftc::bus::EstimateTopic(agent), qos);
  const double value = xhat == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(xhat);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  long long forged = 0;
  while (std::chrono::steady_clock::now() < end && !ftc::g_stop_requested.load()) {
    long long k = -1;
    bus.WaitUntil(std::chrono::steady_clock::now() + std::chrono::milliseconds(100), [&] {
      while (!reader->empty()) {
        const auto& m = reader->front().sample;
        if (static_cast<int>(m.agent()) == agent && std::isfinite(m.xhat())) k = m.step();
        reader->PopFront();
      }
      return k >= 0;
    });
    if (k < 0) continue;
    ftc_msgs::Estimate m =
        ftc::bus::ToMsg(claim >= 0 ? claim : agent, k + 1, ftc::LeaderEstimate{value, 0.0}, ftc::bus::WallClockNs());
    writer->Write(m);
    ++forged;
  }
  std::printf("forged %lld samples\n", forged);
  bus.Shutdown();
  return 0;
}
