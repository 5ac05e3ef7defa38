// ftc-inject: a hostile peer for tests. Joins a running run (domain and partition from
// <run-dir>/run.json, or any partition with --partition '*') with writers of its own and:
//   --forge estimate  races every estimate follower --agent publishes for period k with a
//                     forged one for period k+1 (or k+1..k+4 with --ahead 4) carrying --xhat
//                     (a number or nan) and the agent id --claim;
//   --forge stop      sends STOP on the run-control topic, again and again;
//   --forge failed    sends a FAILED status for --agent with --text;
//   --forge flood     sends --count stale estimates of period 0 as fast as it can.
// With --secure DIR --identity NAME it joins as a DDS Security participant holding NAME's
// certificate and key from DIR (a stolen identity, or one with rogue permissions).
// It prints how many samples it wrote and the most readers its writer ever matched. Every
// sample must be dropped by the run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "ftc/dds/bus.h"
#include "ftc/dds/translate.h"
#include "ftc/stop_signal.h"

namespace {

using ftc::bus::Qos;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string run_dir;
  std::string forge = "estimate";
  std::string partition;
  int agent = 1;
  int claim = -1;
  int ahead = 1;
  long long count = 20000;
  std::string xhat = "nan";
  std::string text = "intruder was here";
  double seconds = 10.0;
  std::string mode = "lockstep";
  std::string secure;
  std::string identity = "injector";
};

int g_max_matched = 0;  ///< the most readers the forging writer matched at any time

template <typename W>
void Track(const W& writer) {
  g_max_matched = std::max(g_max_matched, writer->Matched());
}

bool Running(Clock::time_point end) {
  return Clock::now() < end && !ftc::g_stop_requested.load();
}

long long ForgeEstimates(ftc::bus::Bus& bus, const Options& o, Clock::time_point end) {
  const auto qos = o.mode == "realtime" ? Qos::kRealtime : Qos::kLockstep;
  auto reader = bus.MakeReader<ftc_msgs::Estimate>(ftc::bus::EstimateTopic(o.agent), qos);
  auto writer = bus.MakeWriter<ftc_msgs::Estimate>(ftc::bus::EstimateTopic(o.agent), qos);
  const double value = o.xhat == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(o.xhat);
  const ftc::bus::WriterId own = writer->Id();
  long long forged = 0;
  while (Running(end)) {
    Track(writer);
    long long k = -1;
    bus.WaitUntil(Clock::now() + std::chrono::milliseconds(100), [&] { return !reader->empty(); });
    {
      auto lock = bus.Lock();
      for (; !reader->empty(); reader->PopFront()) {
        if (reader->front().writer == own) continue;  // its own forgeries come back to it
        const auto& m = reader->front().sample;
        if (static_cast<int>(m.agent()) == o.agent && std::isfinite(m.xhat()[0])) k = std::max<long long>(k, m.step());
      }
    }
    if (k < 0) continue;
    for (int a = 1; a <= o.ahead; ++a) {
      writer->Write(ftc::bus::ToMsg(o.claim >= 0 ? o.claim : o.agent, k + a, ftc::LeaderEstimate{value, 0.0},
                                    ftc::bus::WallClockNs()));
      ++forged;
    }
  }
  return forged;
}

long long Flood(ftc::bus::Bus& bus, const Options& o, Clock::time_point end) {
  const auto qos = o.mode == "realtime" ? Qos::kRealtime : Qos::kLockstep;
  auto writer = bus.MakeWriter<ftc_msgs::Estimate>(ftc::bus::EstimateTopic(o.agent), qos);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // matched by then on loopback
  long long sent = 0;
  while (Running(end) && sent < o.count) {
    Track(writer);
    // Reliable (lock-step) writes block while the readers' histories are full: count only
    // what the middleware took.
    if (writer->Write(ftc::bus::ToMsg(o.agent, 0, ftc::LeaderEstimate{0.0, 0.0}, ftc::bus::WallClockNs()))) ++sent;
  }
  return sent;
}

long long ForgeStop(ftc::bus::Bus& bus, Clock::time_point end) {
  auto writer = bus.MakeWriter<ftc_msgs::RunControl>(ftc::bus::kRunControlTopic, Qos::kCommand);
  long long sent = 0;
  while (Running(end)) {
    Track(writer);
    ftc_msgs::RunControl m;
    m.command(static_cast<unsigned>(ftc::bus::Command::kStop));
    m.seq(1000000 + sent);
    writer->Write(m);
    ++sent;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return sent;
}

long long ForgeFailed(ftc::bus::Bus& bus, const Options& o, Clock::time_point end) {
  auto writer = bus.MakeWriter<ftc_msgs::AgentStatus>(ftc::bus::kStatusTopic, Qos::kStatus, 64);
  std::ifstream in(o.run_dir + "/run.json");
  const auto run = nlohmann::json::parse(in);
  const std::string name = "follower-" + std::to_string(o.agent);
  const long long pid = run["pids"].contains(name) ? run["pids"][name].get<long long>() : 0;
  long long sent = 0;
  while (Running(end)) {
    Track(writer);
    ftc_msgs::AgentStatus m;
    m.agent(static_cast<std::uint32_t>(o.agent));
    m.state(static_cast<std::uint32_t>(ftc::bus::AgentState::kFailed));
    m.pid(pid);  // the genuine pid, as one read from run.json or /proc would claim
    m.message(o.text);
    writer->Write(m);
    ++sent;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return sent;
}

int Forge(const ftc::bus::BusOptions& bo, const Options& o) {
  ftc::bus::Bus bus(bo);
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  long long n = 0;
  if (o.forge == "estimate") n = ForgeEstimates(bus, o, end);
  if (o.forge == "flood") n = Flood(bus, o, end);
  if (o.forge == "stop") n = ForgeStop(bus, end);
  if (o.forge == "failed") n = ForgeFailed(bus, o, end);
  std::printf("forged %lld samples, matched at most %d readers\n", n, g_max_matched);
  bus.Shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ftc-inject: a hostile peer in a running run (tests only)"};
  Options o;
  app.add_option("--run-dir", o.run_dir)->required();
  app.add_option("--forge", o.forge, "estimate | stop | failed | flood")
      ->check(CLI::IsMember({"estimate", "stop", "failed", "flood"}));
  app.add_option("--partition", o.partition, "DDS partition (default: the run's; '*' matches any)");
  app.add_option("--agent", o.agent, "follower whose estimates (or status) are forged");
  app.add_option("--claim", o.claim, "agent id written into the forged sample (default: --agent)");
  app.add_option("--ahead", o.ahead, "forge periods k+1..k+ahead");
  app.add_option("--count", o.count, "flood: samples to send");
  app.add_option("--xhat", o.xhat, "forged xhat (number or nan)");
  app.add_option("--text", o.text, "forged status text");
  app.add_option("--seconds", o.seconds, "how long to keep forging");
  app.add_option("--mode", o.mode, "QoS of the run: lockstep (reliable) or realtime (best effort)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--secure", o.secure, "DDS Security directory holding --identity's files");
  app.add_option("--identity", o.identity, "the identity to join as (with --secure)");
  CLI11_PARSE(app, argc, argv);
  ftc::InstallStopHandlers();  // SIGTERM ends the forging; the count is still printed
  std::ifstream in(o.run_dir + "/run.json");
  const auto run = nlohmann::json::parse(in);
  ftc::bus::BusOptions bo;
  bo.domain = run["domain"].get<int>();
  bo.partition = o.partition.empty() ? run["partition"].get<std::string>() : o.partition;
  bo.name = o.identity;
  bo.security_dir = o.secure;
  try {
    return Forge(bo, o);
  } catch (const std::exception& e) {
    // A denied writer (DDS Security access control) lands here: the tests read this line.
    std::printf("forged 0 samples, matched at most 0 readers\n");
    std::fprintf(stderr, "ftc-inject: error: %s\n", e.what());
    return 1;
  }
}
