#pragma once
// The shared-memory files Fast DDS leaves in /dev/shm when a process dies without deleting
// its participant (SIGKILL, a crash), and their removal: what `fastdds shm clean` does, from
// C++, so that ftc run cleans up after the children it reaped (docs/dds.md, "Shared memory").
//
// Fast DDS 2.9's SHM transport names, per participant, a segment fastrtps_<16 hex> and, per
// listening port, a segment fastrtps_port<N> with the semaphore sem.fastrtps_port<N>_mutex.
// Each has a lock file, the name plus "_el" (or "_sl"), which its owner holds with flock(2)
// while it lives; the kernel releases the lock when the owner dies, however it dies. A lock
// that can be taken therefore marks a dead owner's files.

#include <string>
#include <vector>

namespace ftc::bus {

/// What one sweep of a shared-memory directory found.
struct ShmSweep {
  int segments_removed = 0;         ///< participant segments of dead processes (2 files each)
  int ports_removed = 0;            ///< ports of dead processes (3 files each)
  int in_use = 0;                   ///< segments and ports whose owner lives (left alone)
  int young = 0;                    ///< unlocked or lockless, but younger than the minimum age (left alone)
  std::vector<std::string> errors;  ///< "FILE: reason" for each file that could not be removed
};

/// Removes Fast DDS's shared-memory files in `dir` whose lock file no process holds. A lock file
/// younger than `min_age_s` is left alone: its owner may be between creating it and locking it.
/// Files of other users that cannot be removed are reported in `errors`, never thrown.
ShmSweep RemoveDeadShmFiles(const std::string& dir = "/dev/shm", double min_age_s = 2.0);

/// "2 segments and 1 port" (for logs); empty when the sweep removed nothing.
std::string Describe(const ShmSweep& sweep);

}  // namespace ftc::bus
