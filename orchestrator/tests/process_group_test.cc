// Child processes: started with their output in the log, reaped by PID with how they ended,
// and terminated (SIGTERM, then SIGKILL after the grace) when they do not end by themselves.
#include "ftc/process_group.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace ftc {
namespace {

std::string TempLog(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ftc-pg-" + std::to_string(::getpid()) + "-" + name)).string();
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ChildProcess Sh(const std::string& name, const std::string& script) {
  ChildProcess c;
  c.name = name;
  c.argv = {"/bin/sh", "-c", script};
  c.log_path = TempLog(name);
  return c;
}

bool Alive(pid_t pid) {
  return ::kill(pid, 0) == 0;
}

TEST(ProcessGroup, ReapsExitCodesAndSignalsAndKeepsTheOutput) {
  ProcessGroup g;
  g.Start(Sh("ok", "echo hello; exit 0"));
  g.Start(Sh("seven", "echo oops >&2; exit 7"));
  g.Start(Sh("killed", "kill -9 $$"));
  ASSERT_TRUE(g.WaitAll(10.0));
  EXPECT_FALSE(g.AnyRunning());
  EXPECT_EQ(g.children()[0].ExitDescription(), "exited with code 0");
  EXPECT_EQ(g.children()[1].ExitDescription(), "exited with code 7");
  EXPECT_EQ(g.children()[2].ExitDescription().rfind("killed by signal 9", 0), 0u) << g.children()[2].ExitDescription();
  EXPECT_EQ(Read(g.children()[0].log_path), "hello\n");
  EXPECT_EQ(Read(g.children()[1].log_path), "oops\n");
  for (const auto& c : g.children()) std::filesystem::remove(c.log_path);
}

// The run key's channel: what stdin_text holds reaches the child's stdin, and a child that
// exits before reading it neither blocks nor kills the parent (SIGPIPE).
TEST(ProcessGroup, HandsTheChildItsStdinText) {
  ProcessGroup g;
  ChildProcess c = Sh("stdin", "read line; echo \"got $line\"");
  c.stdin_text = "0123abcd\n";
  g.Start(c);
  ChildProcess gone = Sh("gone", "exit 0");
  gone.stdin_text = std::string(100, 'k') + "\n";
  g.Start(gone);
  ASSERT_TRUE(g.WaitAll(10.0));
  EXPECT_EQ(Read(g.children()[0].log_path), "got 0123abcd\n");
  EXPECT_EQ(g.children()[1].exit_code, 0);
  ChildProcess none = Sh("none", "if read line; then echo \"read $line\"; else echo eof; fi");
  g.Start(none);  // no stdin_text: /dev/null
  ASSERT_TRUE(g.WaitAll(10.0));
  EXPECT_EQ(Read(g.children()[2].log_path), "eof\n");
  for (const auto& ch : g.children()) std::filesystem::remove(ch.log_path);
}

TEST(ProcessGroup, LastLoggedErrorIsTheMessageOfTheLastErrorLine) {
  const std::string path = TempLog("errors");
  std::ofstream(path) << "[2026-01-01 00:00:00.000] [ftc-follower] [info] follower 2: starting\n"
                         "[2026-01-01 00:00:00.001] [ftc-follower] [error] ftc-follower 2: first\n"
                         "[2026-01-01 00:00:00.002] [ftc-follower] [error] ftc-follower 2: cannot reserve 9 bytes\x01\n"
                         "[2026-01-01 00:00:00.003] [ftc-follower] [info] bye\n";
  EXPECT_EQ(LastLoggedError(path), "ftc-follower 2: cannot reserve 9 bytes?");
  std::ofstream(path) << "[t] [p] [info] nothing wrong\n";
  EXPECT_EQ(LastLoggedError(path), "");
  std::filesystem::remove(path);
  EXPECT_EQ(LastLoggedError(path), "");  // no log at all
}

TEST(ProcessGroup, ReapReturnsEachExitOnce) {
  ProcessGroup g;
  g.Start(Sh("quick", "exit 3"));
  g.Start(Sh("slow", "exec sleep 30"));
  std::vector<std::size_t> ended;
  for (int i = 0; i < 100 && ended.empty(); ++i) {
    ended = g.Reap();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(ended, std::vector<std::size_t>{0});
  EXPECT_TRUE(g.Reap().empty());
  EXPECT_TRUE(g.children()[1].running);
  g.TerminateAll(2.0);
  EXPECT_FALSE(g.children()[1].running);
  EXPECT_EQ(g.children()[1].signal, SIGTERM);
  for (const auto& c : g.children()) std::filesystem::remove(c.log_path);
}

TEST(ProcessGroup, AChildThatIgnoresSigtermIsKilledAfterTheGrace) {
  ProcessGroup g;
  g.Start(Sh("stubborn", "trap '' TERM; echo ready; while :; do sleep 0.05; done"));
  const pid_t pid = g.children()[0].pid;
  for (int i = 0; i < 100 && Read(g.children()[0].log_path).empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the trap is set
  const auto t = std::chrono::steady_clock::now();
  g.TerminateAll(0.5);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  EXPECT_EQ(g.children()[0].signal, SIGKILL);
  EXPECT_GE(took, 0.4);
  EXPECT_FALSE(Alive(pid));
  std::filesystem::remove(g.children()[0].log_path);
}

// A frozen child (SIGSTOP) handles SIGTERM at once: it is continued with it, not left to the
// SIGKILL after the grace.
TEST(ProcessGroup, AFrozenChildIsTerminatedWithoutWaitingForTheGrace) {
  ProcessGroup g;
  g.Start(Sh("frozen", "exec sleep 30"));
  const pid_t pid = g.children()[0].pid;
  ::kill(pid, SIGSTOP);
  const auto t = std::chrono::steady_clock::now();
  g.TerminateAll(5.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  EXPECT_EQ(g.children()[0].signal, SIGTERM);
  EXPECT_LT(took, 2.0);
  std::filesystem::remove(g.children()[0].log_path);
}

TEST(ProcessGroup, AMissingExecutableExits127WithTheReasonInItsLog) {
  ProcessGroup g;
  ChildProcess c;
  c.name = "missing";
  c.argv = {"/nonexistent/ftc-follower"};
  c.log_path = TempLog("missing");
  g.Start(c);
  ASSERT_TRUE(g.WaitAll(10.0));
  EXPECT_EQ(g.children()[0].exit_code, 127);
  EXPECT_NE(Read(c.log_path).find("exec failed"), std::string::npos);
  std::filesystem::remove(c.log_path);
}

TEST(ProcessGroup, AnUnwritableLogIsAnErrorNamingIt) {
  ProcessGroup g;
  ChildProcess c = Sh("nolog", "exit 0");
  c.log_path = "/nonexistent/dir/x.log";
  try {
    g.Start(c);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create log /nonexistent/dir/x.log"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(g.children().empty());
}

TEST(ProcessGroup, DestructionEndsEveryChild) {
  pid_t pid = -1;
  std::string log;
  {
    ProcessGroup g;
    g.Start(Sh("orphan", "exec sleep 30"));
    pid = g.children()[0].pid;
    log = g.children()[0].log_path;
    ASSERT_TRUE(Alive(pid));
  }
  EXPECT_FALSE(Alive(pid));
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace ftc
