#include "ftc/dds/shm_files.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utime.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>

namespace ftc::bus {
namespace {

namespace fs = std::filesystem;

/// A directory laid out as Fast DDS 2.9 lays out /dev/shm (shm_files.h), with lock files held
/// or not by this test, as a live or a dead owner would leave them.
class ShmDir : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/ftc_shm_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    for (void* p : maps_) ::munmap(p, 1);
    for (int fd : held_) ::close(fd);
    fs::remove_all(dir_);
  }
  /// Creates `name`, `seconds_old` old.
  void Touch(const std::string& name, long seconds_old = 10) {
    std::ofstream(dir_ + "/" + name) << "x";
    const std::time_t t = std::time(nullptr) - seconds_old;
    const utimbuf times{t, t};
    ASSERT_EQ(::utime((dir_ + "/" + name).c_str(), &times), 0);
  }
  /// Holds `name`'s lock as a live owner does, in another open file description.
  void Hold(const std::string& name) {
    const int fd = ::open((dir_ + "/" + name).c_str(), O_RDWR);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    held_.push_back(fd);
  }
  std::set<std::string> Left() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.insert(e.path().filename().string());
    return out;
  }
  /// Maps `name` as a process that writes to a port does.
  void Map(const std::string& name) {
    const int fd = ::open((dir_ + "/" + name).c_str(), O_RDWR);
    ASSERT_GE(fd, 0);
    void* p = ::mmap(nullptr, 1, PROT_READ, MAP_SHARED, fd, 0);
    ASSERT_NE(p, MAP_FAILED);
    maps_.push_back(p);
    held_.push_back(fd);
  }
  std::string dir_;
  std::vector<int> held_;
  std::vector<void*> maps_;
};

TEST_F(ShmDir, RemovesTheFilesOfDeadOwnersAndLeavesTheLivingAndTheUnrelated) {
  // A dead participant's segment and a dead listener's port (the lock taken by no one).
  Touch("fastrtps_0123456789abcdef");
  Touch("fastrtps_0123456789abcdef_el");
  Touch("fastrtps_port7413");
  Touch("fastrtps_port7413_el");
  Touch("sem.fastrtps_port7413_mutex");
  // A live participant and a live port: their lock is held.
  Touch("fastrtps_fedcba9876543210");
  Touch("fastrtps_fedcba9876543210_el");
  Hold("fastrtps_fedcba9876543210_el");
  Touch("fastrtps_port7415");
  Touch("fastrtps_port7415_el");
  Touch("sem.fastrtps_port7415_mutex");
  Hold("fastrtps_port7415_el");
  // Someone else's files, and a name that only looks like Fast DDS's.
  Touch("other_program_el");
  Touch("fastrtps_short_el");
  const ShmSweep sweep = RemoveDeadShmFiles(dir_, 2.0);
  EXPECT_EQ(sweep.segments_removed, 1);
  EXPECT_EQ(sweep.ports_removed, 1);
  EXPECT_EQ(sweep.in_use, 2);
  EXPECT_TRUE(sweep.errors.empty());
  EXPECT_EQ(Left(), (std::set<std::string>{"fastrtps_fedcba9876543210", "fastrtps_fedcba9876543210_el",
                                           "fastrtps_port7415", "fastrtps_port7415_el", "sem.fastrtps_port7415_mutex",
                                           "other_program_el", "fastrtps_short_el"}));
  EXPECT_EQ(Describe(sweep), "1 segment and 1 port");
}

TEST_F(ShmDir, LeavesAnUnlockedLockFileYoungerThanTheMinimumAge) {
  // Its owner may be between creating the lock file and locking it.
  Touch("fastrtps_0123456789abcdef", 0);
  Touch("fastrtps_0123456789abcdef_el", 0);
  Touch("fastrtps_port7413", 0);  // a port whose listener is still creating its lock file
  const ShmSweep sweep = RemoveDeadShmFiles(dir_, 2.0);
  EXPECT_EQ(sweep.segments_removed + sweep.ports_removed, 0);
  EXPECT_EQ(sweep.young, 2);  // ftc run judges them again once they are old enough
  EXPECT_EQ(Left().size(), 3U);
  EXPECT_EQ(Describe(sweep), "");
  // Once old enough, it is a dead owner's.
  const ShmSweep later = RemoveDeadShmFiles(dir_, 0.0);
  EXPECT_EQ(later.segments_removed, 1);
  EXPECT_EQ(later.ports_removed, 1);
  EXPECT_TRUE(Left().empty());
}

TEST_F(ShmDir, RemovesAPortWithoutLockFileThatNoProcessMaps) {
  // A listener that exited cleanly removed its lock file; a writer that was killed never left
  // the port, so its segment and semaphore stayed.
  Touch("fastrtps_port7413");
  Touch("sem.fastrtps_port7413_mutex");
  Touch("sem.fastrtps_port7417_mutex");  // a semaphore whose port is gone
  // The same, but a writer still lives and maps the port.
  Touch("fastrtps_port7415");
  Touch("sem.fastrtps_port7415_mutex");
  Map("fastrtps_port7415");
  const ShmSweep sweep = RemoveDeadShmFiles(dir_, 2.0);
  EXPECT_EQ(sweep.ports_removed, 2);
  EXPECT_EQ(sweep.in_use, 1);
  EXPECT_EQ(Left(), (std::set<std::string>{"fastrtps_port7415", "sem.fastrtps_port7415_mutex"}));
}

TEST(ShmFiles, AMissingDirectoryIsAnEmptySweep) {
  const ShmSweep sweep = RemoveDeadShmFiles("/nonexistent/ftc_shm", 0.0);
  EXPECT_EQ(sweep.segments_removed + sweep.ports_removed + sweep.in_use, 0);
  EXPECT_TRUE(sweep.errors.empty());
}

}  // namespace
}  // namespace ftc::bus
