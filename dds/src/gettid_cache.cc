// A per-thread cache for gettid(2), for Debian's build of Fast DDS 2.9.
//
// Debian compiles Fast DDS without NDEBUG, so the debug checks of `WriterProxy` run in the
// release package: every call that touches a writer proxy asserts that the calling thread
// owns the reader's mutex, and asks the kernel for its thread id through
// `syscall(__NR_gettid)` to do so. That is about 8 system calls per sample received; on this
// VM a system call costs about 1 us and is a large part of what a delivery costs
// (docs/dds.md, "gettid").
//
// This file defines `syscall` in every ftc executable that links ftc_dds (it is an INTERFACE
// source of the library), so the dynamic linker binds Fast DDS's calls to it instead of
// libc's. A gettid is answered from a thread-local copy; every other call goes to libc's
// `syscall` unchanged. A thread's id never changes, except in the child of a fork, where the
// one surviving thread gets a new one: a fork handler invalidates every cached copy.
//
// The arguments are forwarded as six longs read with va_arg, the way glibc's own generic
// `syscall` (sysdeps/unix/sysv/linux/syscall.c) reads them: the kernel takes at most six.
// Reading past the arguments a caller actually passed reads that caller's stack, which
// AddressSanitizer would flag in an instrumented caller, hence no_sanitize.
#include <dlfcn.h>
#include <pthread.h>
#include <sys/syscall.h>

#include <atomic>
#include <cstdarg>

namespace {

using SyscallFn = long (*)(long, ...);

std::atomic<unsigned> g_generation{1};
thread_local unsigned t_generation = 0;
thread_local long t_tid = 0;

SyscallFn LibcSyscall() {
  static const SyscallFn kLibcSyscall = [] {
    auto* p = reinterpret_cast<SyscallFn>(dlsym(RTLD_NEXT, "syscall"));
    // After a fork, the child's thread ids are new: drop every cached copy.
    pthread_atfork(nullptr, nullptr, [] { g_generation.fetch_add(1, std::memory_order_relaxed); });
    return p;
  }();
  return kLibcSyscall;
}

}  // namespace

extern "C" __attribute__((no_sanitize("address"))) long syscall(long number, ...) {  // NOLINT
  va_list ap;
  va_start(ap, number);
  const long a0 = va_arg(ap, long);
  const long a1 = va_arg(ap, long);
  const long a2 = va_arg(ap, long);
  const long a3 = va_arg(ap, long);
  const long a4 = va_arg(ap, long);
  const long a5 = va_arg(ap, long);
  va_end(ap);
  const SyscallFn libc = LibcSyscall();
  if (number == SYS_gettid) {
    const unsigned g = g_generation.load(std::memory_order_relaxed);
    if (t_generation != g) {
      t_tid = libc(SYS_gettid);
      t_generation = g;
    }
    return t_tid;
  }
  return libc(number, a0, a1, a2, a3, a4, a5);
}
