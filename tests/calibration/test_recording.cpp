// imu.csv reading: the lpv_sim format round-trips, and every bad recording is an error naming
// the file and the line/sample.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "calib_test_support.hpp"
#include "lpv_tracker/calibration/pitch_calibration.hpp"

namespace lc = lpv_tracker::calibration;
namespace fs = std::filesystem;

namespace {

const char* const kHeader = "t,ax,ay,az,gx,gy,gz\n";

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(LPV_TRACKER_BINARY_DIR) / "tests" / "calib_recording" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  // n rows at 100 Hz of a robot at rest, level; row `bad` (1-based) replaced by `bad_row`.
  static std::string rows(std::size_t n, std::size_t bad = 0, const std::string& bad_row = "") {
    std::string s = kHeader;
    char buf[200];
    for (std::size_t i = 1; i <= n; ++i) {
      if (i == bad) {
        s += bad_row + "\n";
        continue;
      }
      std::snprintf(buf, sizeof buf, "%.9g,0.01,-0.02,9.81,0.001,-0.002,0.0005\n",
                    double(i - 1) * 0.01);
      s += buf;
    }
    return s;
  }
  // Expects read_imu_csv(path) to throw a RecordingError whose message names the file and
  // contains `needle`; returns it.
  static lc::RecordingError expect_error(const std::string& path, const std::string& needle) {
    try {
      lc::read_imu_csv(path);
    } catch (const lc::RecordingError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
      return e;
    }
    ADD_FAILURE() << path << ": no error";
    return lc::RecordingError(path, 0, 0, "none");
  }
  fs::path dir_;
};

}  // namespace

TEST_F(RecordingTest, LpvSimFormatRoundTripsAndGivesThePeriod) {
  lc::test::TiltTable c;
  c.duration = 10.0;
  const lc::test::Synthetic s = lc::test::make_tilt_table(c);
  std::string text = kHeader;
  char buf[256];
  for (std::size_t i = 0; i < s.recording.samples.size(); ++i) {  // as lpv_sim prints it
    const auto& f = s.recording.samples[i].specific_force;
    const auto& w = s.recording.samples[i].angular_rate;
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.recording.time[i],
                  f.x(), f.y(), f.z(), w.x(), w.y(), w.z());
    text += buf;
  }
  const lc::ImuRecording r = lc::read_imu_csv(write("imu.csv", text));
  ASSERT_EQ(r.samples.size(), s.recording.samples.size());
  EXPECT_NEAR(r.period, 0.01, 1e-12);
  for (std::size_t i = 0; i < r.samples.size(); i += 97) {
    EXPECT_NEAR(r.samples[i].specific_force.x(), s.recording.samples[i].specific_force.x(), 1e-7);
    EXPECT_NEAR(r.samples[i].angular_rate.y(), s.recording.samples[i].angular_rate.y(), 1e-9);
  }
  // The same fit as on the in-memory recording (9 significant digits lose nothing that matters).
  const lc::CalibrationResult a = lc::calibrate_pitch_filter(r);
  const lc::CalibrationResult b = lc::calibrate_pitch_filter(s.recording);
  EXPECT_NEAR(a.r / b.r, 1.0, 1e-4);
  EXPECT_NEAR(a.initial_bias, b.initial_bias, 1e-5);
}

TEST_F(RecordingTest, MissingEmptyHeaderOnlyAndShortFilesAreErrors) {
  expect_error((dir_ / "absent.csv").string(), "cannot open");
  expect_error(write("empty.csv", ""), "empty file");
  expect_error(write("header.csv", kHeader), "no samples");
  const lc::RecordingError e = expect_error(write("short.csv", rows(50)), "too short: 50 samples");
  EXPECT_EQ(e.line(), 0u);
  expect_error(write("bad_header.csv", "time,ax,ay,az,gx,gy,gz\n0,0,0,9.8,0,0,0\n"),
               "line 1: expected the header 't,ax,ay,az,gx,gy,gz'");
}

TEST_F(RecordingTest, OnlyRegularFilesAreRead) {  // a FIFO would block, /dev/zero never end
  const std::string fifo = (dir_ / "fifo.csv").string();
  fs::remove(fifo);  // from an earlier run
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_error(fifo, "is a FIFO, not a regular file");
  expect_error("/dev/zero", "is a character device, not a regular file");
}

TEST_F(RecordingTest, NanAndMalformedValuesNameTheRow) {
  lc::RecordingError e = expect_error(write("nan.csv", rows(300, 123, "1.22,0.01,nan,9.81,0,0,0")),
                                      "line 124 (sample 123): ay is nan");
  EXPECT_EQ(e.line(), 124u);
  EXPECT_EQ(e.sample(), 123u);
  expect_error(write("inf.csv", rows(300, 7, "0.06,0.01,0,9.81,0,inf,0")),
               "line 8 (sample 7): gy is inf");
  expect_error(write("text.csv", rows(300, 9, "0.08,0.01,0,9.81,x,0,0")),
               "line 10 (sample 9): gx: not a number: 'x'");
  expect_error(write("cols.csv", rows(300, 5, "0.04,0.01,0,9.81,0,0")),
               "line 6 (sample 5): expected 7 columns");
  expect_error(write("blank.csv", rows(300, 5, "")), "line 6: blank line inside the data");
}

TEST_F(RecordingTest, NonMonotonicAndIrregularStampsNameTheRow) {
  // Sample 200 carries t = 1.0 s, before sample 199 (t = 1.98 s).
  expect_error(write("back.csv", rows(300, 200, "1.0,0.01,0,9.81,0,0,0")),
               "line 201 (sample 200): time stamp t = 1 s is not after the previous 1.98 s");
  expect_error(write("dup.csv", rows(300, 200, "1.98,0.01,0,9.81,0,0,0")),
               "line 201 (sample 200): time stamp t = 1.98 s is not after");
  // A sample 5 ms late (t = 1.495 s instead of 1.49 s): a 15 ms step, irregular.
  expect_error(write("jitter.csv", rows(300, 150, "1.495,0.01,0,9.81,0,0,0")),
               "line 151 (sample 150): irregular sampling: step 0.015 s from t = 1.48 s");
  // A gap (a dropped sample): the step is twice the median period.
  std::string gap = rows(300);
  const std::string row = "1.5,0.01,-0.02,9.81,0.001,-0.002,0.0005\n";
  gap.erase(gap.find(row), row.size());
  expect_error(write("gap.csv", gap), "irregular sampling: step 0.02 s from t = 1.49 s");
}
