#include "ftc/process_group.h"

#include "ftc/launch_plan.h"  // ShellLine
#include "ftc/status_gate.h"  // PrintableText

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace ftc {

std::string ChildProcess::ExitDescription() const {
  if (external) return "external (not started by ftc)";
  if (running) return "running";
  if (signal != 0) return std::string("killed by signal ") + std::to_string(signal) + " (" + strsignal(signal) + ")";
  return "exited with code " + std::to_string(exit_code);
}

std::string LastLoggedError(const std::string& log_path) {
  std::ifstream in(log_path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  constexpr std::streamoff kTail = 16384;  // 16 KiB
  in.seekg(std::max<std::streamoff>(0, size - kTail));
  std::string line;
  std::string found;
  while (std::getline(in, line)) {
    for (const char* level : {"] [error] ", "] [critical] "}) {
      if (const auto at = line.find(level); at != std::string::npos) found = line.substr(at + std::strlen(level));
    }
  }
  return PrintableText(found, 300);
}

char ProcessState(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return '?';
  // "pid (comm) S ...": comm may hold spaces and parentheses, the state follows the last ')'.
  const auto close = stat.rfind(')');
  if (close == std::string::npos || close + 2 >= stat.size()) return '?';
  return stat[close + 2] == 't' ? 'T' : stat[close + 2];
}

ProcessGroup::~ProcessGroup() {
  TerminateAll(2.0);
}

void ProcessGroup::AddExternal(ChildProcess child) {
  child.external = true;
  child.running = false;
  child.pid = 0;
  children_.push_back(std::move(child));
}

void ProcessGroup::Start(ChildProcess child) {
  const int log_fd = ::open(child.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (log_fd < 0) throw std::runtime_error("cannot create log " + child.log_path + ": " + std::strerror(errno));
  int in_pipe[2] = {-1, -1};
  if (!child.stdin_text.empty() && ::pipe2(in_pipe, O_CLOEXEC) != 0) {
    ::close(log_fd);
    throw std::runtime_error("cannot start " + child.name + ": pipe: " + std::strerror(errno));
  }
  std::vector<char*> args;
  for (auto& a : child.argv) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    for (int fd : in_pipe)
      if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot start " + child.name + ": fork: " + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: die with the orchestrator, write into the log, exec.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    const int in = in_pipe[0] >= 0 ? in_pipe[0] : ::open("/dev/null", O_RDONLY);
    if (in >= 0) ::dup2(in, STDIN_FILENO);
    // Do not inherit the orchestrator's DDS sockets: a shared socket would steal its datagrams.
    ::close_range(3, ~0U, 0);
    ::execvp(args[0], args.data());
    const char* msg = "exec failed\n";
    (void)!::write(STDERR_FILENO, msg, std::strlen(msg));
    ::_exit(127);
  }
  ::close(log_fd);
  if (in_pipe[0] >= 0) {
    // A few dozen bytes: far below the pipe's buffer, so the write does not wait for the child.
    // A child that already died (exec failed) gets EPIPE, not a SIGPIPE that would end ftc; it
    // is then reaped and reported like any child that exited.
    ::close(in_pipe[0]);
    struct sigaction ignore {};
    struct sigaction old {};
    ignore.sa_handler = SIG_IGN;
    ::sigaction(SIGPIPE, &ignore, &old);
    (void)!::write(in_pipe[1], child.stdin_text.data(), child.stdin_text.size());
    ::sigaction(SIGPIPE, &old, nullptr);
    ::close(in_pipe[1]);
  }
  child.pid = pid;
  child.running = true;
  children_.push_back(std::move(child));
}

std::vector<std::size_t> ProcessGroup::Reap() {
  std::vector<std::size_t> exited;
  for (std::size_t i = 0; i < children_.size(); ++i) {
    ChildProcess& c = children_[i];
    if (!c.running) continue;
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.running = false;
      if (WIFEXITED(status)) c.exit_code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) c.signal = WTERMSIG(status);
      exited.push_back(i);
    } else if (r < 0 && errno == ECHILD) {
      c.running = false;
      exited.push_back(i);
    }
  }
  return exited;
}

bool ProcessGroup::AnyRunning() const {
  for (const auto& c : children_) {
    if (c.running) return true;
  }
  return false;
}

bool ProcessGroup::WaitAll(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    Reap();
    if (!AnyRunning()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  Reap();
  return !AnyRunning();
}

void ProcessGroup::Signal(std::size_t index, int sig) {
  if (index >= children_.size() || !children_[index].running) return;
  ::kill(children_[index].pid, sig);
  if (sig != SIGKILL) ::kill(children_[index].pid, SIGCONT);
}

void ProcessGroup::TerminateAll(double grace_s, int first) {
  Reap();
  for (auto& c : children_) {
    if (!c.running) continue;
    ::kill(c.pid, first);
    ::kill(c.pid, SIGCONT);  // a stopped (frozen) child handles `first` only once it runs again
  }
  if (WaitAll(grace_s)) return;
  for (auto& c : children_) {
    if (c.running) ::kill(c.pid, SIGKILL);
  }
  WaitAll(5.0);
}

Finished RunToCompletion(const std::vector<std::string>& argv) {
  Finished r;
  std::FILE* p = ::popen((ShellLine(argv) + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) {
    if (r.output.size() < 2000) r.output += buf;
  }
  const int status = ::pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  while (!r.output.empty() && (r.output.back() == '\n' || r.output.back() == '\r')) r.output.pop_back();
  return r;
}

}  // namespace ftc
