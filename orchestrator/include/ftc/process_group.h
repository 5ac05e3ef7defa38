#pragma once
// Child processes started by the orchestrator: fork/exec with the output in a log file, the
// child asks the kernel for SIGTERM if the orchestrator dies (PR_SET_PDEATHSIG), and every
// child is reaped by PID. Nothing else is ever signalled.

#include <sys/types.h>

#include <string>
#include <vector>

#include "ftc/cli_common.h"  // ExecutableDir

namespace ftc {

struct ChildProcess {
  std::string name;               ///< "leader", "follower-3", "plant"
  std::vector<std::string> argv;  ///< argv[0] is the executable path
  std::string log_path;
  /// Written to the child's stdin (a pipe, closed after it) when not empty: the run key
  /// (ftc/dds/run_key.h), which no other user can read there. Empty: stdin is /dev/null.
  std::string stdin_text;
  pid_t pid = -1;
  bool running = false;
  bool external = false;  ///< another program plays this part (--plant external): never started
  int exit_code = -1;     ///< when exited normally
  int signal = 0;         ///< when killed by a signal
  [[nodiscard]] std::string ExitDescription() const;
};

/// The message of the last error (or critical) line of an ftc log ("[time] [program] [error]
/// message"), made printable and cut at 300 bytes; empty when there is none. Reads the last
/// 16 KiB only. What a process that exited at start (a record it could not reserve, a bad
/// option) said, so that the run's reason carries it, not only the log.
std::string LastLoggedError(const std::string& log_path);

/// The scheduler state of a process on this machine, from /proc/PID/stat: 'R' running, 'S'
/// sleeping, 'T' stopped (SIGSTOP), 't' traced, 'Z' zombie, ...; '?' when it cannot be read.
char ProcessState(pid_t pid);

class ProcessGroup {
 public:
  ProcessGroup() = default;
  ~ProcessGroup();  ///< terminates and reaps whatever is still running
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts a child. Throws std::runtime_error naming the child on failure.
  void Start(ChildProcess child);
  /// Holds the place of a process that another program provides (--plant external), so that
  /// children()[a] stays agent a; it is never started, signalled or reaped.
  void AddExternal(ChildProcess child);
  /// Reaps children that exited; returns the indices that exited in this call.
  std::vector<std::size_t> Reap();
  /// `first` (SIGTERM by default) to every running child, then SIGKILL after `grace_s`; reaps all.
  void TerminateAll(double grace_s, int first = 15);
  /// `sig` to child `index` if it runs (and SIGCONT after it, for a frozen one, unless it is
  /// SIGKILL); Reap or TerminateAll collects it.
  void Signal(std::size_t index, int sig);
  /// Waits up to timeout_s for every child to exit by itself.
  bool WaitAll(double timeout_s);

  std::vector<ChildProcess>& children() { return children_; }
  [[nodiscard]] bool AnyRunning() const;

 private:
  std::vector<ChildProcess> children_;
};

/// A short command run to completion (ssh/scp set-up and collection, openssl): its exit code
/// (-1: it could not run or was killed) and what it printed on stdout and stderr, at most
/// 2000 bytes, trailing newlines removed (ssh's own reason when it fails: "Connection timed
/// out", "Permission denied").
struct Finished {
  int rc = -1;
  std::string output;
};
Finished RunToCompletion(const std::vector<std::string>& argv);

}  // namespace ftc
