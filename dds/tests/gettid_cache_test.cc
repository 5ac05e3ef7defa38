// The gettid cache (src/gettid_cache.cc) must answer exactly what the kernel would, in every
// thread and after a fork, and pass every other system call through unchanged. The reference
// for a thread's id is /proc/thread-self, which the kernel resolves to "PID/task/TID".
#include <dlfcn.h>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace {

long KernelTid() {
  char buf[PATH_MAX] = {};
  const ssize_t n = ::readlink("/proc/thread-self", buf, sizeof buf - 1);
  if (n <= 0) return -1;
  const std::string s(buf, static_cast<std::size_t>(n));
  return std::stol(s.substr(s.rfind('/') + 1));
}

TEST(GettidCache, TheProcessUsesThisSyscall) {
  // Fast DDS's calls bind to the first `syscall` in the global scope: ours, not libc's.
  void* global = dlsym(RTLD_DEFAULT, "syscall");
  void* next = dlsym(RTLD_NEXT, "syscall");
  ASSERT_NE(global, nullptr);
  ASSERT_NE(next, nullptr);
  EXPECT_NE(global, next);
}

TEST(GettidCache, EveryThreadGetsItsOwnKernelId) {
  EXPECT_EQ(syscall(SYS_gettid), KernelTid());
  EXPECT_EQ(syscall(SYS_gettid), syscall(SYS_gettid));
  constexpr int kThreads = 8;
  std::vector<long> cached(kThreads, 0);
  std::vector<long> kernel(kThreads, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      const long first = syscall(SYS_gettid);
      cached[static_cast<std::size_t>(i)] = syscall(SYS_gettid) == first ? first : -1;
      kernel[static_cast<std::size_t>(i)] = KernelTid();
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < kThreads; ++i) {
    EXPECT_EQ(cached[static_cast<std::size_t>(i)], kernel[static_cast<std::size_t>(i)]) << "thread " << i;
    EXPECT_NE(cached[static_cast<std::size_t>(i)], syscall(SYS_gettid)) << "thread " << i;
  }
}

TEST(GettidCache, AForkedChildGetsItsNewId) {
  const long parent = syscall(SYS_gettid);  // cached in this thread now
  ASSERT_EQ(parent, KernelTid());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child's only thread has the id of the new process.
    const long tid = syscall(SYS_gettid);
    ::_exit(tid == ::getpid() && tid == KernelTid() && tid != parent ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the child saw its parent's cached thread id";
  EXPECT_EQ(syscall(SYS_gettid), parent);
}

TEST(GettidCache, OtherCallsPassThroughWithResultAndErrno) {
  EXPECT_EQ(syscall(SYS_getpid), ::getpid());
  errno = 0;
  EXPECT_EQ(syscall(SYS_close, -1), -1);
  EXPECT_EQ(errno, EBADF);
  // Six arguments: FUTEX_WAKE on a word nobody waits on wakes nobody.
  int word = 0;
  EXPECT_EQ(syscall(SYS_futex, &word, FUTEX_WAKE, 1, nullptr, nullptr, 0), 0);
  // FUTEX_WAIT with a value that does not match returns at once with EAGAIN.
  errno = 0;
  EXPECT_EQ(syscall(SYS_futex, &word, FUTEX_WAIT, 1, nullptr, nullptr, 0), -1);
  EXPECT_EQ(errno, EAGAIN);
}

}  // namespace
