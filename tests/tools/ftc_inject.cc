// ftc-inject: a hostile peer for tests. Joins a running run (domain and partition from
// <run-dir>/run.json, or any partition with --partition '*') with writers of its own and:
//   --forge estimate  races every estimate follower --agent publishes for period k with a
//                     forged one for period k+1 (or k+1..k+4 with --ahead 4) carrying --xhat
//                     (a number or nan) and the agent id --claim;
//   --forge stop      sends STOP on the run-control topic, again and again;
//   --forge failed    sends a FAILED status for --agent with --text;
//   --forge flood     sends --count stale estimates of period 0 as fast as it can;
//   --forge idle      joins --domain with a participant and nothing else (--foreign: without
//                     ftc's user data, as a ROS 2 node or another program would) and waits;
//   --forge takeover  the start-up takeover of an unprivileged local user: it needs no run
//                     directory. It watches /proc for follower --agent's process, takes the
//                     domain, partition and pid from its command line (world-readable), joins
//                     with a GUID prefix whose bytes 4-5 carry that pid (Fast DDS's layout: what
//                     a pid check on the GUID would accept), answers READY for the agent with
//                     its own writer table before the agent can, and relays the agent's
//                     estimates with xhat + --bias and its controls unchanged.
// With --secure DIR --identity NAME it joins as a DDS Security participant holding NAME's
// certificate and key from DIR (a stolen identity, or one with rogue permissions).
// It prints how many samples it wrote and the most readers its writer ever matched. Every
// sample must be dropped by the run.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "ftc/cli_enum.h"
#include "ftc/dds/bus.h"
#include "ftc/dds/translate.h"
#include "ftc/stop_signal.h"
#include "ftc_version.h"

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
  ftc::Mode mode = ftc::Mode::kLockstep;
  std::string secure;
  std::string identity = "injector";
  double bias = 0.01;
  int domain = -1;
  bool foreign = false;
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
  const auto qos = o.mode == ftc::Mode::kRealtime ? Qos::kRealtime : Qos::kLockstep;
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
  const auto qos = o.mode == ftc::Mode::kRealtime ? Qos::kRealtime : Qos::kLockstep;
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

/// The command line of the first process of ftc-follower for `agent`: pid and argv.
std::optional<std::pair<long long, std::vector<std::string>>> FindFollower(int agent) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = e.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline");
    std::vector<std::string> argv;
    for (std::string word; std::getline(in, word, '\0');) argv.push_back(word);
    if (argv.empty() || argv[0].find("ftc-follower") == std::string::npos) continue;
    for (std::size_t i = 0; i + 1 < argv.size(); ++i)
      if (argv[i] == "--agent" && argv[i + 1] == std::to_string(agent)) return std::make_pair(std::stoll(pid), argv);
  }
  return std::nullopt;
}

std::string ArgAfter(const std::vector<std::string>& argv, const std::string& flag) {
  for (std::size_t i = 0; i + 1 < argv.size(); ++i)
    if (argv[i] == flag) return argv[i + 1];
  return "";
}

/// A Fast DDS XML profile that gives the participant GUID prefix bytes 4-5 = pid's low 16 bits.
void UseGuidPrefixOf(long long pid) {
  const std::string path = "/tmp/ftc-inject-" + std::to_string(::getpid()) + ".xml";
  char prefix[64];
  std::snprintf(prefix, sizeof prefix, "01.0f.aa.bb.%02llx.%02llx.00.00.de.ad.be.ef", pid & 0xff, (pid >> 8) & 0xff);
  std::ofstream(path) << "<?xml version=\"1.0\"?><profiles xmlns=\"http://www.eprosima.com/XMLSchemas/"
                         "fastRTPS_Profiles\"><participant profile_name=\"p\" is_default_profile=\"true\"><rtps>"
                         "<prefix>"
                      << prefix << "</prefix></rtps></participant></profiles>\n";
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", path.c_str(), 1);
}

int Takeover(Options o) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  std::optional<std::pair<long long, std::vector<std::string>>> target;
  while (!target && Running(end)) {
    target = FindFollower(o.agent);
    if (!target) std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  if (!target) {
    std::printf("forged 0 samples, matched at most 0 readers\n");
    return 1;
  }
  const long long pid = target->first;
  UseGuidPrefixOf(pid);
  ftc::bus::BusOptions bo;
  bo.domain = std::stoi(ArgAfter(target->second, "--domain"));
  bo.partition = ArgAfter(target->second, "--partition");
  bo.max_participants = std::stoi(ArgAfter(target->second, "--max-participants"));
  bo.name = "follower-" + std::to_string(o.agent);
  ftc::bus::Bus bus(bo);
  const auto qos = o.mode == ftc::Mode::kRealtime ? Qos::kRealtime : Qos::kLockstep;
  auto status = bus.MakeWriter<ftc_msgs::AgentStatus>(ftc::bus::kStatusTopic, Qos::kStatus, 64);
  auto est_in = bus.MakeReader<ftc_msgs::Estimate>(ftc::bus::EstimateTopic(o.agent), qos);
  auto est_out = bus.MakeWriter<ftc_msgs::Estimate>(ftc::bus::EstimateTopic(o.agent), qos);
  auto ctl_in = bus.MakeReader<ftc_msgs::Control>(ftc::bus::ControlTopic(o.agent), qos);
  auto ctl_out = bus.MakeWriter<ftc_msgs::Control>(ftc::bus::ControlTopic(o.agent), qos);
  const ftc::bus::WriterTable mine = {{ftc::bus::EstimateTopic(o.agent), est_out->Id()},
                                      {ftc::bus::ControlTopic(o.agent), ctl_out->Id()}};
  long long sent = 0;
  auto ready_until = Clock::now() + std::chrono::seconds(5);
  while (Running(end)) {
    Track(est_out);
    if (Clock::now() < ready_until) {
      ftc_msgs::AgentStatus m;
      m.agent(static_cast<std::uint32_t>(o.agent));
      m.state(static_cast<std::uint32_t>(ftc::bus::AgentState::kReady));
      m.pid(pid);
      m.seq(sent + 1);
      m.writers(ftc::bus::FormatWriterTable(mine));
      m.version(FTC_BUILD_VERSION);  // what `ftc --version` prints to anyone
      status->Write(m);
      ++sent;
    }
    bus.WaitUntil(Clock::now() + std::chrono::milliseconds(2), [&] { return !est_in->empty() || !ctl_in->empty(); });
    std::vector<ftc_msgs::Estimate> estimates;
    std::vector<ftc_msgs::Control> controls;
    {
      auto lock = bus.Lock();  // taken under the lock, written after it (a write delivers to est_in)
      for (; !est_in->empty(); est_in->PopFront())
        if (est_in->front().writer != est_out->Id()) estimates.push_back(est_in->front().sample);
      for (; !ctl_in->empty(); ctl_in->PopFront())
        if (ctl_in->front().writer != ctl_out->Id()) controls.push_back(ctl_in->front().sample);
    }
    for (auto& m : estimates) {
      m.xhat()[0] += o.bias;
      est_out->Write(m);
      ++sent;
    }
    for (const auto& m : controls) {
      ctl_out->Write(m);
      ++sent;
    }
  }
  std::printf("forged %lld samples, matched at most %d readers\n", sent, g_max_matched);
  bus.Shutdown();
  return 0;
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
  app.add_option("--run-dir", o.run_dir, "the run's directory (every forge but takeover)");
  app.add_option("--forge", o.forge, "estimate | stop | failed | flood | takeover | idle")
      ->check(CLI::IsMember({"estimate", "stop", "failed", "flood", "takeover", "idle"}));
  app.add_option("--bias", o.bias, "takeover: added to every relayed xhat");
  app.add_option("--domain", o.domain, "idle: the DDS domain to join");
  app.add_flag("--foreign", o.foreign, "idle: a participant without ftc's user data");
  app.add_option("--partition", o.partition, "DDS partition (default: the run's; '*' matches any)");
  app.add_option("--agent", o.agent, "follower whose estimates (or status) are forged");
  app.add_option("--claim", o.claim, "agent id written into the forged sample (default: --agent)");
  app.add_option("--ahead", o.ahead, "forge periods k+1..k+ahead");
  app.add_option("--count", o.count, "flood: samples to send");
  app.add_option("--xhat", o.xhat, "forged xhat (number or nan)");
  app.add_option("--text", o.text, "forged status text");
  app.add_option("--seconds", o.seconds, "how long to keep forging");
  ftc::AddEnumOption(app, "--mode", o.mode, "QoS of the run: lockstep (reliable) or realtime (best effort)");
  app.add_option("--secure", o.secure, "DDS Security directory holding --identity's files");
  app.add_option("--identity", o.identity, "the identity to join as (with --secure)");
  CLI11_PARSE(app, argc, argv);
  ftc::InstallStopHandlers();  // SIGTERM ends the forging; the count is still printed
  if (o.forge == "idle") {
    ftc::bus::BusOptions bo;
    bo.domain = o.domain;
    bo.name = o.foreign ? "some-ros2-node" : "follower-1";
    bo.ftc_user_data = !o.foreign;
    ftc::bus::Bus bus(bo);
    const auto end =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
    while (Running(end)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::printf("forged 1 samples, matched at most 0 readers\n");  // the participant itself
    bus.Shutdown();
    return 0;
  }
  if (o.forge == "takeover") {
    try {
      return Takeover(o);
    } catch (const std::exception& e) {
      std::printf("forged 0 samples, matched at most 0 readers\n");
      std::fprintf(stderr, "ftc-inject: error: %s\n", e.what());
      return 1;
    }
  }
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
