// Bounded reads (io/bounded_file.hpp): only regular files, at most a size, and never blocking on
// a FIFO; every loader goes through it.
#include "lpv_tracker/io/bounded_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/robot_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"

namespace fs = std::filesystem;
using lpv_tracker::io::ConfigError;
using lpv_tracker::io::FileRefused;
using lpv_tracker::io::kMaxConfigFileBytes;
using lpv_tracker::io::read_bounded_file;

namespace {

class BoundedFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lpv_bounded_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  std::string fifo() const {
    const std::string p = (dir_ / "fifo").string();
    EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
    return p;
  }

  fs::path dir_;
};

std::string refusal(const std::string& path, std::size_t max_bytes) {
  try {
    read_bounded_file(path, max_bytes);
  } catch (const FileRefused& e) {
    return e.what();
  }
  return "(read)";
}

TEST_F(BoundedFileTest, ReadsARegularFileUpToTheLimit) {
  const std::string text(100, 'x');
  EXPECT_EQ(read_bounded_file(write("a", text), 100), text);
  EXPECT_EQ(read_bounded_file(write("empty", ""), 100), "");
  EXPECT_EQ(refusal(write("b", text + "y"), 100), "is 101 bytes, more than the 100-byte limit");
}

TEST_F(BoundedFileTest, RefusesWhatIsNotARegularFile) {
  EXPECT_EQ(refusal(fifo(), 100), "is a FIFO, not a regular file");  // without blocking
  EXPECT_EQ(refusal("/dev/zero", 100), "is a character device, not a regular file");
  EXPECT_EQ(refusal(dir_.string(), 100), "is a directory, not a regular file");
  EXPECT_EQ(refusal((dir_ / "absent").string(), 100),
            "cannot open the file: No such file or directory");
}

TEST_F(BoundedFileTest, EveryLoaderNamesTheFileAndTheReason) {
  const auto message = [](auto&& load) {
    try {
      load();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(loaded)");
  };
  const std::string f = fifo();
  EXPECT_EQ(message([&] { lpv_tracker::io::load_gain_file("/dev/zero"); }),
            "/dev/zero: is a character device, not a regular file");
  EXPECT_EQ(message([&] { lpv_tracker::io::load_robot_file(f); }),
            f + ": is a FIFO, not a regular file");
  const std::string big = write("big.yaml", "# " + std::string(kMaxConfigFileBytes, 'x') + "\n");
  EXPECT_EQ(message([&] { lpv_tracker::io::load_scenario_file(big); }),
            big + ": is " + std::to_string(kMaxConfigFileBytes + 3) + " bytes, more than the " +
                std::to_string(kMaxConfigFileBytes) + "-byte limit");
}

}  // namespace
