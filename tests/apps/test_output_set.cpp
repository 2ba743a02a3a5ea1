// OutputSet (src/apps/output_set.hpp): outputs published as one set by one rename.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "output_set.hpp"

namespace lpv_tracker {
namespace apps {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kNames = {"trace.csv", "imu.csv", "metrics.json"};

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(LPV_TRACKER_BINARY_DIR) / "tests" / "output_set" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_set(const fs::path& out, const std::string& tag) {
  OutputSet set(out.string(), kNames);
  for (const auto& n : kNames) set.write(n, tag + " " + n);
  set.publish();
}

/// Entries of `dir` whose name starts with '.' (staging or previous-set directories).
int hidden_entries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string()[0] == '.';
  return n;
}

/// The PID of a child that has already exited.
pid_t dead_pid() {
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  int st = 0;
  ::waitpid(p, &st, 0);
  return p;
}

TEST(OutputSet, PublishesANewDirectoryAndReplacesAnOldSetWhole) {
  const fs::path root = fresh_dir("replace");
  const fs::path out = root / "run";
  write_set(out, "first");
  EXPECT_EQ(read(out / "imu.csv"), "first imu.csv");
  write_set(out, "second");
  for (const auto& n : kNames) EXPECT_EQ(read(out / n), "second " + n);
  EXPECT_EQ(hidden_entries(root), 0);
}

TEST(OutputSet, AFailureBeforePublishLeavesTheOldSetAndNoStaging) {
  const fs::path root = fresh_dir("failure");
  const fs::path out = root / "run";
  write_set(out, "old");
  {
    OutputSet set(out.string(), kNames);
    EXPECT_TRUE(fs::is_directory(set.staging()));
    set.write("trace.csv", "new trace");
    // An exception here (a full disk, an unencodable name) unwinds without publish().
  }
  for (const auto& n : kNames) EXPECT_EQ(read(out / n), "old " + n);
  EXPECT_EQ(hidden_entries(root), 0);
}

TEST(OutputSet, PublishNeedsEveryOutput) {
  const fs::path root = fresh_dir("incomplete");
  OutputSet set((root / "run").string(), kNames);
  set.write("trace.csv", "x");
  EXPECT_THROW(set.publish(), std::logic_error);
  EXPECT_FALSE(fs::exists(root / "run"));
}

TEST(OutputSet, RefusesADirectoryWithOtherFiles) {
  const fs::path root = fresh_dir("foreign");
  fs::create_directories(root / "run");
  std::ofstream(root / "run" / "notes.txt") << "mine";
  std::ofstream(root / "run" / "trace.csv.tmp.123") << "old litter";  // the earlier scheme's
  try {
    OutputSet set((root / "run").string(), kNames);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'notes.txt'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(root / "run" / "notes.txt"), "mine");
  fs::remove(root / "run" / "notes.txt");
  write_set(root / "run", "new");  // the old litter alone is replaced with the set
  EXPECT_FALSE(fs::exists(root / "run" / "trace.csv.tmp.123"));
}

TEST(OutputSet, RemovesStaleStagingOfDeadProcessesOnly) {
  const fs::path root = fresh_dir("stale");
  const fs::path dead = root / (".run.lpv-out." + std::to_string(dead_pid()));
  const fs::path alive = root / (".run.lpv-out." + std::to_string(::getppid()));
  const fs::path other = root / (".other.lpv-out.1");  // another directory's: not ours to judge
  for (const auto& d : {dead, alive, other}) {
    fs::create_directories(d);
    std::ofstream(d / "trace.csv") << "half";
  }
  write_set(root / "run", "new");
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_TRUE(fs::exists(other));
}

/// Open file descriptors of this process.
int open_fds() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

// A closed file stays open until publish() fsyncs it (one journal commit for the set): publish()
// and an unpublished set's destructor both close every one of them.
TEST(OutputSet, ClosesTheWrittenFilesWhenPublishedOrDropped) {
  const fs::path root = fresh_dir("fds");
  const int before = open_fds();
  {
    OutputSet set((root / "dropped").string(), kNames);
    set.write("trace.csv", "x");
    set.write("imu.csv", "y");
    EXPECT_EQ(open_fds(), before + 2);
  }
  EXPECT_EQ(open_fds(), before);
  write_set(root / "published", "z");
  EXPECT_EQ(open_fds(), before);
  for (const auto& n : kNames) EXPECT_EQ(read(root / "published" / n), "z " + n);
}

TEST(OutputSet, RefusesAFileInPlaceOfTheDirectory) {
  const fs::path root = fresh_dir("file");
  std::ofstream(root / "run") << "a file";
  EXPECT_THROW(OutputSet((root / "run").string(), kNames), std::runtime_error);
}

}  // namespace
}  // namespace apps
}  // namespace lpv_tracker
