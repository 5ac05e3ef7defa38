#include "ftc/records.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <filesystem>
#include <fstream>
#include <limits>

namespace ftc {
namespace {

class CollectSink : public StepSink {
 public:
  void OnStep(const StepRecord& r) override {
    ks.push_back(r.k);
    xhat2.push_back(r.xhat[1]);
    x0.push_back(r.x0);
    present2.push_back(r.Present(1));
  }
  std::vector<long long> ks;
  std::vector<bool> present2;
  std::vector<double> xhat2;
  std::vector<double> x0;
};

std::filesystem::path DirPath() {
  return std::filesystem::temp_directory_path() / ("ftc_records_" + std::to_string(::getpid()));
}

std::string Dir() {
  std::filesystem::create_directories(DirPath());
  return DirPath().string();
}

/// The scratch directory goes when the test binary ends (a forked child ends with _exit or a
/// signal, so only the parent removes it).
const struct RemoveRecordsDirAtExit {
  ~RemoveRecordsDirAtExit() {
    std::error_code ec;
    std::filesystem::remove_all(DirPath(), ec);
  }
} kRemoveRecordsDirAtExit;

Scenario Small() {
  Scenario s = PaperExample();
  s.simulation.duration = 4 * s.simulation.dt;  // periods 0..4
  return s;
}

void WriteRun(const std::string& dir, int leader_periods, int follower2_periods, bool nan_at_3 = false) {
  RecordWriter l(dir + "/leader.bin", RecordKind::kLeader, 0, kLeaderFields, 5);
  for (int k = 0; k < leader_periods; ++k) {
    const double r[3] = {0.5 * k, 1.0, 2.0};
    ASSERT_TRUE(l.Append(k, r));
  }
  for (int i = 1; i <= 5; ++i) {
    RecordWriter f(dir + "/f" + std::to_string(i) + ".bin", RecordKind::kFollower, i, kFollowerFields, 5);
    const int periods = i == 2 ? follower2_periods : 5;
    for (int k = 0; k < periods; ++k) {
      const double r[5] = {1.0, 2.0, 10.0 * i + k + 0.1,
                           (nan_at_3 && k == 3) ? std::numeric_limits<double>::quiet_NaN() : 4.0, 5.0};
      ASSERT_TRUE(f.Append(k, r));
    }
  }
}

std::vector<RecordFile> Followers(const std::string& dir) {
  std::vector<RecordFile> f;
  for (int i = 1; i <= 5; ++i) f.push_back(ReadRecordFile(dir + "/f" + std::to_string(i) + ".bin"));
  return f;
}

TEST(Records, RoundTripAndMerge) {
  const std::string dir = Dir() + "/full";
  std::filesystem::create_directories(dir);
  WriteRun(dir, 5, 5);
  const RecordFile l = ReadRecordFile(dir + "/leader.bin");
  ASSERT_TRUE(l.error.empty()) << l.error;
  EXPECT_EQ(l.k.size(), 5u);
  EXPECT_EQ(l.expected, 5);
  CollectSink sink;
  const MergeResult m = MergeRecords(Small(), l, Followers(dir), sink);
  EXPECT_EQ(m.periods, 5);
  EXPECT_TRUE(m.problem.empty()) << m.problem;
  EXPECT_EQ(sink.xhat2[3], 23.1);
  EXPECT_EQ(sink.x0[4], 2.0);
}

/// A run in the plane: Small() with a second axis (the same leader and followers).
Scenario Plane() {
  Scenario s = Small();
  s.extra_axes.push_back({s.leader, s.followers});
  return s;
}

class AxesCollect : public AxesSink {
 public:
  void OnStep(const std::vector<StepRecord>& axes) override {
    d.push_back(static_cast<int>(axes.size()));
    x0_2.push_back(axes.at(1).x0);
    xhat2_2.push_back(axes.at(1).xhat[1]);
    u5_1.push_back(axes.at(0).u[4]);
  }
  std::vector<int> d;
  std::vector<double> x0_2, xhat2_2, u5_1;
};

// Records in R^d hold one block of fields per axis, axis 1 first (records.h): the merge hands
// axis a the a-th block of every file.
TEST(Records, EachAxisTakesItsBlockOfEveryRecord) {
  const std::string dir = Dir() + "/plane";
  std::filesystem::create_directories(dir);
  {
    RecordWriter l(dir + "/leader.bin", RecordKind::kLeader, 0, 2 * kLeaderFields, 5);
    for (int k = 0; k < 5; ++k) {
      const double r[6] = {0.5 * k, 1.0, 2.0, -0.5 * k, -1.0, -2.0};  // axis 1, then axis 2
      ASSERT_TRUE(l.Append(k, r));
    }
    for (int i = 1; i <= 5; ++i) {
      RecordWriter f(dir + "/f" + std::to_string(i) + ".bin", RecordKind::kFollower, i, 2 * kFollowerFields, 5);
      for (int k = 0; k < 5; ++k) {
        const double r[10] = {1, 2, 3, 4, 10.0 * i + k, 6, 7, -10.0 * i - k, 9, 10};
        ASSERT_TRUE(f.Append(k, r));
      }
    }
  }
  AxesCollect sink;
  const MergeResult m = MergeAxesRecords(Plane(), ReadRecordFile(dir + "/leader.bin"), Followers(dir), sink);
  ASSERT_TRUE(m.problem.empty()) << m.problem;
  EXPECT_EQ(m.periods, 5);
  EXPECT_EQ(sink.d, std::vector<int>(5, 2));
  EXPECT_EQ(sink.x0_2[3], -1.5);    // the leader's fourth field: axis 2's x0
  EXPECT_EQ(sink.xhat2_2[3], -23);  // follower 2's eighth field: axis 2's xhat
  EXPECT_EQ(sink.u5_1[4], 54);      // follower 5's fifth field: axis 1's u
  // The records of a run on a line do not pass for a plane's, and the reverse: named, not misread.
  CollectSink scalar;
  const MergeResult line = MergeRecords(Small(), ReadRecordFile(dir + "/leader.bin"), Followers(dir), scalar);
  EXPECT_EQ(line.periods, 0);
  EXPECT_EQ(line.problem,
            "the leader recorded 6 values per period, but a run in dimension 1 records 3 (records of another run?)");
  EXPECT_TRUE(scalar.ks.empty());
  const std::string flat = Dir() + "/flat";
  std::filesystem::create_directories(flat);
  WriteRun(flat, 5, 5);
  const MergeResult plane = MergeAxesRecords(Plane(), ReadRecordFile(flat + "/leader.bin"), Followers(flat), sink);
  EXPECT_NE(plane.problem.find("run in dimension 2 records 6"), std::string::npos) << plane.problem;
}

TEST(Records, MissingPeriodsStopTheMergeAndNameTheAgent) {
  const std::string dir = Dir() + "/short";
  std::filesystem::create_directories(dir);
  WriteRun(dir, 5, 3);
  CollectSink sink;
  const MergeResult m = MergeRecords(Small(), ReadRecordFile(dir + "/leader.bin"), Followers(dir), sink);
  EXPECT_EQ(m.periods, 3);
  EXPECT_NE(m.problem.find("follower 2 recorded periods 0..2"), std::string::npos) << m.problem;
}

// --on-agent-loss continue: follower 2 was lost after period 2; the merge goes on without it.
TEST(Records, ALostFollowerMayEndEarlyAndIsAbsentAfterwards) {
  const std::string dir = Dir() + "/lost";
  std::filesystem::create_directories(dir);
  WriteRun(dir, 5, 3);
  CollectSink sink;
  const MergeResult m = MergeRecords(Small(), ReadRecordFile(dir + "/leader.bin"), Followers(dir), sink, nullptr, {2});
  EXPECT_EQ(m.periods, 5);
  EXPECT_TRUE(m.problem.empty()) << m.problem;
  EXPECT_EQ(sink.present2, (std::vector<bool>{true, true, true, false, false}));
  EXPECT_EQ(sink.xhat2[2], 22.1);  // its own record while it lasted
  // Another follower that ends early is still a problem, lost list or not.
  const std::string dir1 = Dir() + "/lost1";
  std::filesystem::create_directories(dir1);
  WriteRun(dir1, 5, 3);
  CollectSink sink1;
  const MergeResult m1 =
      MergeRecords(Small(), ReadRecordFile(dir1 + "/leader.bin"), Followers(dir1), sink1, nullptr, {4});
  EXPECT_EQ(m1.periods, 3);
  EXPECT_NE(m1.problem.find("follower 2 recorded periods 0..2"), std::string::npos) << m1.problem;
}

TEST(Records, TruncatedLastRecordIsIgnored) {
  const std::string dir = Dir() + "/trunc";
  std::filesystem::create_directories(dir);
  WriteRun(dir, 5, 5);
  const auto path = dir + "/leader.bin";
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 7);
  EXPECT_EQ(ReadRecordFile(path).k.size(), 4u);
}

// A writer killed with SIGKILL (no destructor, no flush) keeps every record it appended, even
// past its expected size, and the reader takes exactly those from the reserved file.
TEST(Records, AKilledWriterKeepsEveryAppendedRecord) {
  const std::string path = Dir() + "/killed.bin";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    RecordWriter w(path, RecordKind::kLeader, 0, kLeaderFields, 4);
    for (int k = 0; k < 7; ++k) {
      const double r[3] = {1.0 * k, 2.0 * k, 3.0 * k};
      if (!w.Append(k, r)) ::_exit(1);
    }
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  const RecordFile f = ReadRecordFile(path);
  ASSERT_TRUE(f.error.empty()) << f.error;
  ASSERT_EQ(f.k.size(), 7u);  // the file holds room for 8: the count in the header says 7
  EXPECT_GT(std::filesystem::file_size(path), 64u + 7u * 32u);
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(f.k[static_cast<std::size_t>(k)], k);
    EXPECT_EQ(f.values[static_cast<std::size_t>(3 * k + 2)], 3.0 * k);
  }
}

// A file that cannot grow (here: past RLIMIT_FSIZE) makes Append return false with the reason
// and the path, and no signal: the space is reserved before a page is touched.
TEST(Records, AFileThatCannotGrowIsAnErrorNotACrash) {
  const std::string path = Dir() + "/limited.bin";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{256, 256};  // room for the header and 6 leader records, not for 8
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(10);
    RecordWriter w(path, RecordKind::kLeader, 0, kLeaderFields, 4);
    const double r[3] = {1.0, 2.0, 3.0};
    for (int k = 0; k < 4; ++k) {
      if (!w.Append(k, r)) ::_exit(11);  // within the reserved size
    }
    if (w.Append(4, r)) ::_exit(12);  // growing to 8 records exceeds the limit
    const bool named = w.error().find(path) != std::string::npos && w.error().find("reserve") != std::string::npos;
    ::_exit(named ? 0 : 13);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(ReadRecordFile(path).k.size(), 4u);  // what was appended is kept
}

// A file closed normally is trimmed to its records.
TEST(Records, AClosedFileHoldsExactlyItsRecords) {
  const std::string path = Dir() + "/closed.bin";
  {
    RecordWriter w(path, RecordKind::kFollower, 1, kFollowerFields, 1000);
    const double r[5] = {1, 2, 3, 4, 5};
    ASSERT_TRUE(w.Append(0, r));
    ASSERT_TRUE(w.Append(1, r));
  }
  EXPECT_EQ(std::filesystem::file_size(path), 64u + 2u * 48u);
  EXPECT_EQ(ReadRecordFile(path).k.size(), 2u);
}

TEST(Records, NonFiniteValuesAreReportedNotMerged) {
  const std::string dir = Dir() + "/nan";
  std::filesystem::create_directories(dir);
  WriteRun(dir, 5, 5, true);
  CollectSink sink;
  const MergeResult m = MergeRecords(Small(), ReadRecordFile(dir + "/leader.bin"), Followers(dir), sink);
  EXPECT_EQ(m.periods, 3);
  EXPECT_NE(m.problem.find("follower 1 vhat = nan"), std::string::npos) << m.problem;
}

TEST(Records, BadFilesAreNamed) {
  EXPECT_NE(ReadRecordFile("/nonexistent.bin").error.find("missing record file"), std::string::npos);
  const std::string path = Dir() + "/garbage.bin";
  std::ofstream(path) << "hello, this is not a record file at all, but long enough for a header..........";
  EXPECT_NE(ReadRecordFile(path).error.find("not an ftc record file"), std::string::npos);
}

}  // namespace
}  // namespace ftc
