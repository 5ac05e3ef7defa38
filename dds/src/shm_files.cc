#include "ftc/dds/shm_files.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <regex>
#include <set>

namespace ftc::bus {

namespace {

enum class Kind { kSegment, kPort };

/// The lock files of Fast DDS's segments and ports (shm_files.h), with the kind they lock.
bool IsLockFile(const std::string& name, Kind* kind) {
  static const std::regex kSegmentLock("^fastrtps_[0-9a-z]{16}_(el|sl)$");
  static const std::regex kPortLock("^fastrtps_port[0-9]{1,5}_(el|sl)$");
  if (std::regex_match(name, kSegmentLock)) {
    *kind = Kind::kSegment;
    return true;
  }
  if (std::regex_match(name, kPortLock)) {
    *kind = Kind::kPort;
    return true;
  }
  return false;
}

/// Whether some process holds `path`'s lock: taking it exclusively, without waiting, fails.
/// On success the lock is held through `*fd` until the caller closes it.
bool LockHeld(const std::string& path, int* fd) {
  *fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (*fd < 0) return true;  // gone or unreadable: not ours to judge
  if (::flock(*fd, LOCK_EX | LOCK_NB) == 0) return false;
  ::close(*fd);
  *fd = -1;
  return true;
}

/// Every file that some process has mapped, as /proc/PID/maps names it (a process of another
/// user, whose maps cannot be read, has files this user cannot remove either).
std::set<std::string> MappedFiles() {
  std::set<std::string> out;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return out;
  while (const dirent* e = ::readdir(proc)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    std::ifstream maps(std::string("/proc/") + e->d_name + "/maps");
    for (std::string line; std::getline(maps, line);) {
      const auto slash = line.find(" /");
      if (slash == std::string::npos) continue;
      std::string path = line.substr(slash + 1);
      if (const auto del = path.rfind(" (deleted)"); del != std::string::npos) path.erase(del);
      out.insert(path);
    }
  }
  ::closedir(proc);
  return out;
}

void Remove(const std::string& path, ShmSweep* sweep) {
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) sweep->errors.push_back(path + ": " + std::strerror(errno));
}

}  // namespace

ShmSweep RemoveDeadShmFiles(const std::string& dir, double min_age_s) {
  ShmSweep sweep;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return sweep;  // no such directory: nothing of Fast DDS's either
  std::vector<std::pair<std::string, Kind>> locks;
  std::set<std::string> names;
  while (const dirent* e = ::readdir(d)) {
    Kind kind{};
    if (IsLockFile(e->d_name, &kind)) locks.emplace_back(e->d_name, kind);
    names.insert(e->d_name);
  }
  ::closedir(d);
  const std::time_t now = std::time(nullptr);
  auto old_enough = [&](const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && static_cast<double>(now - st.st_mtime) >= min_age_s;
  };
  for (const auto& [name, kind] : locks) {
    const std::string lock = dir + "/" + name;
    struct stat st {};
    if (::stat(lock.c_str(), &st) != 0) continue;  // removed meanwhile
    int fd = -1;
    if (LockHeld(lock, &fd)) {
      ++sweep.in_use;
      continue;
    }
    if (static_cast<double>(now - st.st_mtime) < min_age_s) {
      ::close(fd);
      ++sweep.young;
      continue;
    }
    // Removed while the lock is held, so that no process takes it over half-removed.
    const std::string base = name.substr(0, name.size() - 3);  // without "_el"
    Remove(dir + "/" + base, &sweep);
    if (kind == Kind::kPort) Remove(dir + "/sem." + base + "_mutex", &sweep);
    Remove(lock, &sweep);
    ::close(fd);
    ++(kind == Kind::kPort ? sweep.ports_removed : sweep.segments_removed);
  }
  // A port's segment outlives its lock file when its listener exited cleanly but a process that
  // wrote to it was killed: the port counts its users, and the killed one never left. Such a
  // port, and a port semaphore without its port, are dead once no process maps them.
  static const std::regex kPort("^fastrtps_port[0-9]{1,5}$");
  static const std::regex kPortMutex("^sem\\.(fastrtps_port[0-9]{1,5})_mutex$");
  std::vector<std::string> orphans;
  for (const std::string& name : names) {
    std::smatch m;
    const bool port = std::regex_match(name, kPort);
    const bool mutex = !port && std::regex_match(name, m, kPortMutex);
    const std::string base = port ? name : mutex ? m[1].str() : "";
    if (base.empty() || names.count(base + "_el") != 0 || names.count(base + "_sl") != 0) continue;
    if (mutex && names.count(base) != 0) continue;  // removed with its port
    if (old_enough(dir + "/" + name))
      orphans.push_back(name);
    else
      ++sweep.young;
  }
  if (orphans.empty()) return sweep;
  const std::set<std::string> mapped = MappedFiles();
  for (const std::string& name : orphans) {
    const bool port = std::regex_match(name, kPort);
    const std::string mutex = "sem." + name + "_mutex";
    if (mapped.count(dir + "/" + name) != 0 || (port && mapped.count(dir + "/" + mutex) != 0)) {
      ++sweep.in_use;
      continue;
    }
    Remove(dir + "/" + name, &sweep);
    if (port) Remove(dir + "/" + mutex, &sweep);
    ++sweep.ports_removed;
  }
  return sweep;
}

std::string Describe(const ShmSweep& sweep) {
  auto count = [](int n, const char* one) { return std::to_string(n) + " " + one + (n == 1 ? "" : "s"); };
  std::string out;
  if (sweep.segments_removed > 0) out = count(sweep.segments_removed, "segment");
  if (sweep.ports_removed > 0) out += (out.empty() ? "" : " and ") + count(sweep.ports_removed, "port");
  return out;
}

}  // namespace ftc::bus
