// ftc: the orchestrator and command line. Subcommands: simulate, design, validate, scenario,
// report, run. Exit codes: kExitCodes below (also in `ftc --help` and the README).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>
#include "ftc/logging.h"

#include "ftc/cli_checks.h"
#include "ftc/cli_common.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/report_command.h"
#include "ftc/run_output.h"
#include "ftc/scenario_yaml.h"
#include "ftc/simulate_command.h"
#include "ftc_version.h"
#ifdef FTC_WITH_DDS
#include "ftc/collect_command.h"
#include "ftc/run_command.h"
#include "ftc/security.h"
#endif

namespace {

using ftc::kExitError;
using ftc::kExitInvalid;
using ftc::kExitOk;
using ftc::Level;
using ftc::Logf;

/// The subcommand argv names, when it names one that does not exist (CLI11 alone says only
/// "A subcommand is required").
std::string UnknownSubcommand(int argc, char** argv, const CLI::App& app) {
  for (int a = 1; a < argc; ++a) {
    if (argv[a][0] == '-') continue;  // an option of ftc itself (--help, --version)
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      if (sub->get_name() == argv[a]) return "";
    return argv[a];
  }
  return "";
}

void AddOverrides(CLI::App* app, ftc::Overrides& o) {
  app->add_option("--protocol", o.protocol, "autonomous | non-autonomous");
  app->add_option("--scheme", o.scheme, "euler | implicit");
  app->add_option("--dt", o.dt, "plant integration step [s]");
  app->add_option("--period", o.period, "observer/controller period h [s] (default dt)");
  app->add_option("--duration", o.duration, "horizon [s]");
  app->add_option("--tolerance", o.tolerance, "settling tolerance for every error");
  app->add_option("--steady-from", o.steady_from, "start of the steady-state window [s]");
}

/// --log-level and --quiet on every command that runs (`ftc security` only groups `init`).
void AddLogOptionsToEveryCommand(CLI::App& app, ftc::LogOptions& log) {
  for (auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_subcommands([](const CLI::App*) { return true; }).empty()) {
      ftc::AddLogOptions(*sub, log);
    } else {
      AddLogOptionsToEveryCommand(*sub, log);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (const std::string bad = ftc::InitLogging("ftc"); !bad.empty()) {
    Logf(Level::kError, "ftc: %s", bad.c_str());
    return kExitInvalid;
  }
  CLI::App app{"ftc: fixed-time leader-follower consensus (Trujillo et al., Nonlinear Dynamics 2020)"};
  app.require_subcommand(1);
  app.footer(ftc::kExitCodesHelp);
  app.set_version_flag("--version", std::string("ftc ") + FTC_BUILD_VERSION);
  std::string scenario;
  std::string out;
  ftc::LogOptions log;
  ftc::Overrides ov;

  auto* sim = app.add_subcommand("simulate", "run the scenario in one process; write trajectory.csv, summary.json");
  sim->add_option("scenario", scenario, "scenario file (default: the paper's example, embedded)");
  sim->add_option("--out", out, "output directory");
  AddOverrides(sim, ov);
  ftc::NetworkOptions sim_net;
  double sim_rate = 0.0;
  auto* sim_network =
      sim->add_option("--network", sim_net.model,
                      "predict a real-time run over this network: loss=F,delay=D,jitter=J,seed=N (docs/dds.md)")
          ->check(ftc::NetworkModel());
  sim->add_option("--rate", sim_rate, "with --network: the loop rate [Hz] of the real-time run (period 1/rate)")
      ->check(CLI::Range(1.0, 100000.0))
      ->needs(sim_network);
  sim->add_option("--stale-after", sim_net.stale_after_s, "with --network: as ftc run's --stale-after [s]")
      ->check(ftc::Positive("seconds"))
      ->needs(sim_network);
  sim->add_option("--control-lead", sim_net.control_lead, "with --network: as ftc run's --control-lead [periods]")
      ->check(CLI::Range(0, 6))
      ->needs(sim_network);

  auto* design = app.add_subcommand("design", "print gains, theorem conditions and bounds");
  design->add_option("scenario", scenario, "scenario file (default: the paper's example)");
  AddOverrides(design, ov);

  auto* validate = app.add_subcommand("validate", "check a scenario file and report every error");
  validate->add_option("scenario", scenario, "scenario file")->required();

  std::vector<std::string> report_dirs;
  std::string report_out;
  auto* report =
      app.add_subcommand("report", "figures (PNG, SVG) and report.html from run directories; several: a comparison");
  report->add_option("dirs", report_dirs, "run directories (trajectory.csv + summary.json)")->required();
  report->add_option("--out", report_out, "comparison output directory");
  bool with_report = false;
  sim->add_flag("--report", with_report, "render the report when the run ends");

  auto* dump = app.add_subcommand("scenario", "print the effective scenario as YAML (defaults filled in)");
  dump->add_option("scenario", scenario, "scenario file (default: the paper's example)");
  AddOverrides(dump, ov);

#ifdef FTC_WITH_DDS
  std::string collect_dir;
  auto* collect = app.add_subcommand(
      "collect", "rebuild trajectory.csv and summary.json of an `ftc run` from its records (after a crash)");
  collect->add_option("run_dir", collect_dir, "the run directory (records/, scenario.yaml, run.json)")->required();
  ftc::SecurityInitOptions sec_opts;
  auto* security = app.add_subcommand("security", "DDS Security for `ftc run --secure` (docs/security.md)");
  security->require_subcommand(1);
  auto* sec_init = security->add_subcommand(
      "init", "create a CA, identities, governance and graph-derived permissions, signed (openssl)");
  ftc::AddSecurityOptions(sec_init, sec_opts);
  ftc::RunOptions run_opts;
  auto* run = app.add_subcommand("run", "run the scenario as separate processes over DDS (lock-step or real time)");
  run->add_option("scenario", scenario, "scenario file (default: the paper's example)");
  run->add_option("--out", out, "output directory");
  AddOverrides(run, ov);
  ftc::AddRunOptions(run, run_opts);
  run->add_flag("--report", with_report, "render the report when the run ends");
#endif

  AddLogOptionsToEveryCommand(app, log);
  if (const std::string unknown = UnknownSubcommand(argc, argv, app); !unknown.empty()) {
    std::string names;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      names += (names.empty() ? "" : ", ") + sub->get_name();
    Logf(Level::kError, "ftc: unknown command '%s' (commands: %s; see ftc --help)\n", unknown.c_str(), names.c_str());
    return kExitInvalid;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version (rc 0) or the error
    return rc == 0 ? kExitOk : kExitInvalid;
  }

  ftc::ApplyLogOptions(log);
  const bool quiet = log.quiet;
  try {
    ftc::InstallStopHandlers();
    if (report->parsed()) return ftc::RunReport(report_dirs, report_out, quiet);
#ifdef FTC_WITH_DDS
    if (collect->parsed()) return ftc::RunCollect(collect_dir, quiet);
    sec_opts.quiet = quiet;
    if (sec_init->parsed()) return ftc::SecurityInit(sec_opts);
#endif
    if (validate->parsed()) {
      const ftc::Scenario s = ftc::LoadScenarioFile(scenario);
      const ftc::GraphModel g = ftc::BuildGraphModel(s.graph);
      const ftc::Design d = ftc::ComputeDesign(s, g);
      if (quiet) return 0;
      std::printf("%s: valid (N = %d, protocol %s, %lld periods of %g s)\n", scenario.c_str(), s.n(),
                  ftc::ProtocolName(s.protocol).c_str(), s.Steps(), s.Period());
      if (!d.AllConditionsHold()) {
        std::printf("note: some theorem conditions do not hold (see `ftc design %s`)\n", scenario.c_str());
      }
      return 0;
    }
    if (sim->parsed() && !sim_net.model.empty() && !ov.scheme) {
      ov.scheme = "implicit";  // as ftc run --mode realtime: forward Euler diverges at loop rates
      if (!quiet) Logf(Level::kInfo, "ftc simulate: --network uses --scheme implicit unless --scheme is given\n");
    }
#ifdef FTC_WITH_DDS
    if (run->parsed() && run_opts.control_lead > 0 && run_opts.mode != "realtime") {
      Logf(Level::kError, "ftc run: --control-lead needs --mode realtime: lock-step has no network delay to lead\n");
      return kExitInvalid;
    }
    if (run->parsed() && run_opts.on_agent_loss == "continue" && run_opts.mode != "realtime") {
      Logf(Level::kError,
           "ftc run: --on-agent-loss continue needs --mode realtime: in lock-step every follower waits "
           "for its neighbours' samples of every period, so the run cannot go on without one\n");
      return kExitInvalid;
    }
    if (run->parsed() && run_opts.mode == "realtime" && !ov.scheme) {
      // Forward Euler diverges within milliseconds at loop rates (docs/sampled-data.md).
      ov.scheme = "implicit";
      Logf(Level::kInfo, "ftc run: real time uses --scheme implicit unless --scheme is given\n");
    }
#endif
    const ftc::Scenario s = ftc::LoadWithOverrides(scenario, ov);
    if (design->parsed()) {
      const ftc::GraphModel g = ftc::BuildGraphModel(s.graph);
      std::printf("%s", ftc::FormatDesign(s, ftc::ComputeDesign(s, g)).c_str());
      return 0;
    }
    if (dump->parsed()) {
      std::printf("%s", ftc::ScenarioToYaml(s).c_str());
      return 0;
    }
    if (sim->parsed()) {
      std::string dir;
      ftc::Scenario sn = s;
      if (sim_rate > 0.0) sn.simulation.period = 1.0 / sim_rate;
      if (auto errors = ftc::ValidateScenario(sn); !errors.empty()) throw ftc::ScenarioError(errors);
      const int rc = ftc::RunSimulate(sn, out, quiet, &dir, sim_net);
      return with_report ? std::max(rc, ftc::RunReport({dir}, "", quiet)) : rc;
    }
#ifdef FTC_WITH_DDS
    if (run->parsed()) {
      std::string dir;
      run_opts.quiet = quiet;
      if (!log.level.empty() || quiet) run_opts.log_level = ftc::LogLevelName();
      if (quiet) run_opts.progress = false;
      const int rc = ftc::RunDistributed(s, out, run_opts, &dir);
      return with_report ? std::max(rc, ftc::RunReport({dir}, "", quiet)) : rc;
    }
#endif
  } catch (const ftc::ScenarioError& e) {
    for (const auto& m : e.errors()) Logf(Level::kError, "ftc: invalid scenario: %s", m.c_str());
    return kExitInvalid;
  } catch (const std::exception& e) {
    Logf(Level::kError, "ftc: error: %s\n", e.what());
    return kExitError;
  }
  return kExitOk;
}
