#include "ftc/report_command.h"

#include "ftc/logging.h"

#include "ftc/cli_common.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace ftc {

int RunReport(const std::vector<std::string>& dirs, const std::string& out, bool quiet) {
  const char* py = std::getenv("FTC_PYTHON");
  const char* script = std::getenv("FTC_REPORT_SCRIPT");
  // An `ftc verify` directory has its own figures (settling time against magnitude, histograms).
  const bool verify = dirs.size() == 1 && ::access((dirs[0] + "/verify.json").c_str(), R_OK) == 0;
  std::vector<std::string> args = {py != nullptr ? py : "/usr/bin/python3", script != nullptr && !verify ? script
                                                                            : verify
                                                                                ? DataDir() + "/ftc_verify_report.py"
                                                                                : DataDir() + "/ftc_report.py"};
  for (const auto& d : dirs) args.push_back(d);
  if (quiet) args.push_back("--quiet");
  if (!out.empty() && !verify) {
    args.push_back("--out");
    args.push_back(out);
  }
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return 1;
  if (pid == 0) {
    ::execv(argv[0], argv.data());
    Logf(Level::kError, "ftc report: cannot run %s (install python3-matplotlib, or set FTC_PYTHON)\n", argv[0]);
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace ftc
