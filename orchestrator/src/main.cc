// ftc: the orchestrator and command line. Subcommands: simulate, design, validate, scenario,
// report, run. Exit codes: kExitCodes below (also in `ftc --help` and the README).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "ftc/cli_checks.h"
#include "ftc/cli_common.h"
#include "ftc/cli_enum.h"
#include "ftc/design.h"
#include "ftc/graph.h"
#include "ftc/logging.h"
#include "ftc/report_command.h"
#include "ftc/run_output.h"
#include "ftc/scenario_yaml.h"
#include "ftc/simulate_command.h"
#include "ftc/verify_command.h"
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

/// The scenario overrides; `protocol` false leaves --protocol to the command (ftc verify's
/// takes "both" too).
void AddOverrides(CLI::App* app, ftc::Overrides& o, bool protocol = true) {
  if (protocol) ftc::AddEnumOption(*app, "--protocol", o.protocol, "the protocol to run");
  ftc::AddEnumOption(*app, "--scheme", o.scheme, "how the plant and the gains are integrated");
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

/// Every subcommand's values, filled in by CLI11, and which subcommand was given.
struct CommandLine {
  std::string scenario;
  std::string out;
  ftc::LogOptions log;
  ftc::Overrides ov;
  ftc::NetworkOptions sim_net;
  double sim_rate = 0.0;
  std::optional<int> sim_lead;  ///< simulate --control-lead: periods, or auto (nullopt; ControlLeadFor)
  bool with_report = false;
  std::vector<std::string> report_dirs;
  std::string report_out;
  CLI::App* sim = nullptr;
  CLI::App* design = nullptr;
  CLI::App* validate = nullptr;
  CLI::App* report = nullptr;
  CLI::App* dump = nullptr;
  ftc::VerifyOptions verify_opts;
  std::string verify_shard;
  std::vector<std::string> verify_merge;
  std::string verify_resume;
  CLI::App* verify = nullptr;
#ifdef FTC_WITH_DDS
  std::string collect_dir;
  ftc::SecurityInitOptions sec_opts;
  ftc::RunOptions run_opts;
  CLI::App* collect = nullptr;
  CLI::App* sec_init = nullptr;
  CLI::App* run = nullptr;
#endif
};

void AddSimulate(CLI::App& app, CommandLine& c) {
  c.sim = app.add_subcommand("simulate", "run the scenario in one process; write trajectory.csv, summary.json");
  c.sim->add_option("scenario", c.scenario, "scenario file (default: the paper's example, embedded)");
  c.sim->add_option("--out", c.out, "output directory");
  AddOverrides(c.sim, c.ov);
  auto* network =
      c.sim
          ->add_option("--network", c.sim_net.model,
                       "predict a real-time run over this network: loss=F,delay=D,jitter=J,seed=N (docs/dds.md)")
          ->check(ftc::NetworkModel());
  c.sim->add_option("--rate", c.sim_rate, "with --network: the loop rate [Hz] of the real-time run (period 1/rate)")
      ->check(CLI::Range(1.0, 100000.0))
      ->needs(network);
  c.sim->add_option("--stale-after", c.sim_net.stale_after_s, "with --network: as ftc run's --stale-after [s]")
      ->check(ftc::Positive("seconds"))
      ->needs(network);
  c.sim
      ->add_option_function<std::string>(
          "--control-lead", [&c](const std::string& text) { c.sim_lead = ftc::ParseControlLead(text); },
          "with --network: as ftc run's --control-lead (auto or periods)")
      ->check(ftc::ControlLeadSpec())
      ->needs(network);
  c.sim->add_flag("--report", c.with_report, "render the report when the run ends");
}

void AddVerify(CLI::App& app, CommandLine& c) {
  ftc::VerifyOptions& o = c.verify_opts;
  c.verify = app.add_subcommand(
      "verify", "settling times against the bounds over many random starts (Monte-Carlo, docs/verify.md)");
  c.verify->add_option("scenario", c.scenario, "scenario file (default: the paper's example)");
  c.verify->add_option("--samples", o.samples, "samples per protocol")->check(CLI::Range(1ULL, 100000000ULL));
  c.verify->add_option("--seed", o.dist.seed, "seed of the sampling (counter-based: samples do not depend on threads)");
  c.verify->add_option("--threads", o.threads, "worker threads (default: every core)")->check(CLI::Range(1, 1024));
  c.verify->add_option("--min-magnitude", o.dist.min_magnitude, "smallest |initial state| drawn")
      ->check(ftc::Positive("magnitude"));
  c.verify->add_option("--max-magnitude", o.dist.max_magnitude, "largest |initial state| drawn")
      ->check(ftc::Positive("magnitude"));
  c.verify->add_option("--explain", o.explain, "exceeding samples per protocol and settling time to rerun finer")
      ->check(CLI::Range(0, 100));
  c.verify
      ->add_option("--search", o.search_evals,
                   "then search for the worst start with NLopt (CRS2, Subplex) in this many runs per settling time")
      ->check(CLI::Range(10, 100000));
  c.verify->add_option("--shard", c.verify_shard, "i/n: run only the i-th of n equal parts of the samples");
  c.verify->add_option("--merge", c.verify_merge, "combine the outputs of the shards in these directories");
  c.verify->add_option("--out", o.out, "output directory");
  c.verify->add_option("--resume", c.verify_resume,
                       "continue the stopped run in this directory (its checkpoint.json) to its whole outputs");
  c.verify->add_flag("--report", c.with_report, "render the figures and report.html when it ends");
  AddOverrides(c.verify, c.ov, false);
  ftc::AddEnumOption(*c.verify, "--protocol", o.protocol, "the protocols to sample (default both)");
}

void AddScenarioCommands(CLI::App& app, CommandLine& c) {
  c.design = app.add_subcommand("design", "print gains, theorem conditions and bounds");
  c.design->add_option("scenario", c.scenario, "scenario file (default: the paper's example)");
  AddOverrides(c.design, c.ov);
  c.validate = app.add_subcommand("validate", "check a scenario file and report every error");
  c.validate->add_option("scenario", c.scenario, "scenario file")->required();
  c.dump = app.add_subcommand("scenario", "print the effective scenario as YAML (defaults filled in)");
  c.dump->add_option("scenario", c.scenario, "scenario file (default: the paper's example)");
  AddOverrides(c.dump, c.ov);
  c.report = app.add_subcommand("report",
                                "figures (PNG, SVG, PDF) and report.html from run directories; several: a comparison");
  c.report->add_option("dirs", c.report_dirs, "run directories (trajectory.csv + summary.json)")->required();
  c.report->add_option("--out", c.report_out, "comparison output directory");
}

#ifdef FTC_WITH_DDS
void AddDistributedCommands(CLI::App& app, CommandLine& c) {
  c.collect = app.add_subcommand(
      "collect", "rebuild trajectory.csv and summary.json of an `ftc run` from its records (after a crash)");
  c.collect->add_option("run_dir", c.collect_dir, "the run directory (records/, scenario.yaml, run.json)")->required();
  auto* security = app.add_subcommand("security", "DDS Security for `ftc run --secure` (docs/security.md)");
  security->require_subcommand(1);
  c.sec_init = security->add_subcommand(
      "init", "create a CA, identities, governance and graph-derived permissions, signed (openssl)");
  ftc::AddSecurityOptions(c.sec_init, c.sec_opts);
  c.run = app.add_subcommand("run", "run the scenario as separate processes over DDS (lock-step or real time)");
  c.run->add_option("scenario", c.scenario, "scenario file (default: the paper's example)");
  c.run->add_option("--out", c.out, "output directory");
  AddOverrides(c.run, c.ov);
  ftc::AddRunOptions(c.run, c.run_opts);
  c.run->add_flag("--report", c.with_report, "render the report when the run ends");
}

int Run(CommandLine& c, const ftc::Scenario& s) {
  std::string dir;
  const bool quiet = c.log.quiet;
  c.run_opts.quiet = quiet;
  if (!c.log.level.empty() || quiet) c.run_opts.log_level = ftc::LogLevelName();
  if (quiet) c.run_opts.progress = false;
  const int rc = ftc::RunDistributed(s, c.out, c.run_opts, &dir);
  return c.with_report ? std::max(rc, ftc::RunReport({dir}, "", quiet)) : rc;
}
#endif

int Validate(const CommandLine& c) {
  const ftc::Scenario s = ftc::LoadScenarioFile(c.scenario);
  const ftc::Design d = ftc::ComputeDesign(s, ftc::BuildGraphModel(s.graph));
  if (c.log.quiet) return kExitOk;
  std::printf("%s: valid (N = %d, protocol %s, %lld periods of %g s)\n", c.scenario.c_str(), s.n(),
              ftc::ProtocolName(s.protocol).c_str(), s.Steps(), s.Period());
  if (!d.AllConditionsHold())
    std::printf("note: some theorem conditions do not hold (see `ftc design %s`)\n", c.scenario.c_str());
  return kExitOk;
}

/// Agents in R^d run in `ftc simulate` and `ftc run` (docs/dimensions.md); `ftc verify`'s
/// batched lanes carry one axis, so it says so instead of checking axis 1 alone.
bool LineOnly(const ftc::Scenario& s, const char* command) {
  if (s.dimension() == 1) return true;
  Logf(Level::kError,
       "ftc %s: dimension %d: agents in the plane or in space run in 'ftc simulate' and 'ftc run' only so far "
       "(the batched lanes carry one axis; docs/dimensions.md)",
       command, s.dimension());
  return false;
}

int Verify(CommandLine& c) {
  ftc::VerifyOptions& o = c.verify_opts;
  o.quiet = c.log.quiet;
  if (!(o.dist.min_magnitude <= o.dist.max_magnitude)) {
    Logf(Level::kError, "ftc verify: --min-magnitude %g is above --max-magnitude %g", o.dist.min_magnitude,
         o.dist.max_magnitude);
    return kExitInvalid;
  }
  std::string dir;
  const auto with_report = [&](int rc) {
    return (c.with_report && rc == kExitOk) ? std::max(rc, ftc::RunReport({dir}, "", c.log.quiet)) : rc;
  };
  if (!c.verify_merge.empty()) return with_report(ftc::RunVerifyMerge(c.verify_merge, o, &dir));
  if (!c.verify_resume.empty()) {
    std::string given;  // the run's own options, which --resume reads from its checkpoint
    for (const CLI::Option* opt : c.verify->get_options()) {
      const std::string name = opt->get_name();
      if (opt->count() > 0 && name != "--resume" && name != "--threads" && name != "--report" && name != "--quiet" &&
          name != "--log-level")
        given += (given.empty() ? "" : ", ") + name;
    }
    if (!given.empty()) {
      Logf(Level::kError,
           "ftc verify --resume: %s belong to the stopped run and are read from %s/checkpoint.json; drop them "
           "(only --threads, --report, --quiet and --log-level may be given)",
           given.c_str(), c.verify_resume.c_str());
      return kExitInvalid;
    }
    return with_report(ftc::RunVerifyResume(c.verify_resume, o, &dir));
  }
  if (!c.verify_shard.empty()) {
    if (const std::string err = ftc::ParseShard(c.verify_shard, &o.shard_index, &o.shard_count); !err.empty()) {
      Logf(Level::kError, "ftc verify: %s", err.c_str());
      return kExitInvalid;
    }
  }
  const ftc::Scenario s = ftc::LoadWithOverrides(c.scenario, c.ov);
  if (!LineOnly(s, "verify")) return kExitInvalid;
  return with_report(ftc::RunVerify(s, o, &dir));
}

int Simulate(const CommandLine& c, const ftc::Scenario& s) {
  std::string dir;
  ftc::Scenario sn = s;
  if (c.sim_rate > 0.0) sn.simulation.period = 1.0 / c.sim_rate;
  if (auto errors = ftc::ValidateScenario(sn); !errors.empty()) throw ftc::ScenarioError(errors);
  ftc::NetworkOptions net = c.sim_net;
  net.control_lead = ftc::ControlLeadFor(c.sim_lead, net.model, sn.Period());
  const int rc = ftc::RunSimulate(sn, c.out, c.log.quiet, &dir, net);
  return c.with_report ? std::max(rc, ftc::RunReport({dir}, "", c.log.quiet)) : rc;
}

/// The scheme a loop-rate command uses unless --scheme is given: forward Euler diverges within
/// milliseconds at loop rates (docs/sampled-data.md).
void DefaultToImplicit(CommandLine& c) {
  if (c.ov.scheme) return;
  if (c.sim->parsed() && !c.sim_net.model.empty()) {
    c.ov.scheme = ftc::Scheme::kImplicit;
    Logf(Level::kInfo, "ftc simulate: --network uses --scheme implicit unless --scheme is given");
  }
#ifdef FTC_WITH_DDS
  if (c.run->parsed() && c.run_opts.mode == ftc::Mode::kRealtime) {
    c.ov.scheme = ftc::Scheme::kImplicit;
    Logf(Level::kInfo, "ftc run: real time uses --scheme implicit unless --scheme is given");
  }
#endif
}

/// Runs the subcommand that was given. Throws ScenarioError and std::exception (main reports them).
int Dispatch(CommandLine& c) {
  const bool quiet = c.log.quiet;
  if (c.report->parsed()) return ftc::RunReport(c.report_dirs, c.report_out, quiet);
  if (c.validate->parsed()) return Validate(c);
  if (c.verify->parsed()) return Verify(c);
#ifdef FTC_WITH_DDS
  if (c.collect->parsed()) return ftc::RunCollect(c.collect_dir, quiet);
  c.sec_opts.quiet = quiet;
  if (c.sec_init->parsed()) return ftc::SecurityInit(c.sec_opts);
#endif
  DefaultToImplicit(c);
  const ftc::Scenario s = ftc::LoadWithOverrides(c.scenario, c.ov);
  if (c.design->parsed()) {
    const ftc::GraphModel g = ftc::BuildGraphModel(s.graph);
    for (int a = 0; a < s.dimension(); ++a) {  // each axis its own design: its u0max and delta_i
      if (s.dimension() > 1) std::printf("%saxis %d of %d:\n", a > 0 ? "\n" : "", a + 1, s.dimension());
      const ftc::Scenario axis = ftc::AxisScenario(s, a);
      std::printf("%s", ftc::FormatDesign(axis, ftc::ComputeDesign(axis, g), g).c_str());
    }
    return kExitOk;
  }
  if (c.dump->parsed()) {
    std::printf("%s", ftc::ScenarioToYaml(s).c_str());
    return kExitOk;
  }
  if (c.sim->parsed()) return Simulate(c, s);
#ifdef FTC_WITH_DDS
  if (c.run->parsed()) return Run(c, s);
#endif
  return kExitOk;
}

/// Parses argv; nullopt to go on, else the exit code (help, version, or an error, printed).
std::optional<int> Parse(CLI::App& app, int argc, char** argv) {
  if (const std::string unknown = UnknownSubcommand(argc, argv, app); !unknown.empty()) {
    std::string names;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      names += (names.empty() ? "" : ", ") + sub->get_name();
    Logf(Level::kError, "ftc: unknown command '%s' (commands: %s; see ftc --help)", unknown.c_str(), names.c_str());
    return kExitInvalid;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version (rc 0) or the error
    return rc == 0 ? kExitOk : kExitInvalid;
  }
  return std::nullopt;
}

}  // namespace

static int Main(int argc, char** argv) {
  if (const std::string bad = ftc::InitLogging("ftc"); !bad.empty()) {
    Logf(Level::kError, "ftc: %s", bad.c_str());
    return kExitInvalid;
  }
  CLI::App app{"ftc: fixed-time leader-follower consensus (Trujillo et al., Nonlinear Dynamics 2020)"};
  app.require_subcommand(1);
  app.footer(ftc::kExitCodesHelp);
  app.set_version_flag("--version", std::string("ftc ") + FTC_BUILD_VERSION);
  CommandLine c;
  AddSimulate(app, c);
  AddScenarioCommands(app, c);
  AddVerify(app, c);
#ifdef FTC_WITH_DDS
  AddDistributedCommands(app, c);
#endif
  AddLogOptionsToEveryCommand(app, c.log);
  if (const auto rc = Parse(app, argc, argv)) return *rc;
  ftc::ApplyLogOptions(c.log);
  try {
    ftc::InstallStopHandlers();
    return Dispatch(c);
  } catch (const ftc::ScenarioError& e) {
    for (const auto& m : e.errors()) Logf(Level::kError, "ftc: %s: %s", e.label().c_str(), m.c_str());
    return kExitInvalid;
  } catch (const std::exception& e) {
    Logf(Level::kError, "ftc: error: %s", e.what());
    return kExitError;
  }
}

int main(int argc, char** argv) {
  return ftc::GuardedMain("ftc", [&] { return Main(argc, argv); });
}
