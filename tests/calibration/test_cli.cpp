// lpv_calibrate end to end: exit codes 0 (written), 1 (bad recording), 3 (q and R not
// separated, nothing written), and the file it writes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "calib_test_support.hpp"
#include "lpv_tracker/io/calibration_file.hpp"

namespace lc = lpv_tracker::calibration;
namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::path(LPV_TRACKER_BINARY_DIR) / "tests" / "calib_cli";
const std::string kTool = std::string(LPV_TRACKER_BINARY_DIR) + "/src/apps/lpv_calibrate";

std::string write_csv(const std::string& name, const lc::ImuRecording& rec) {
  fs::create_directories(kDir);
  const std::string p = (kDir / name).string();
  std::ofstream out(p);
  out << "t,ax,ay,az,gx,gy,gz\n";
  char buf[256];
  for (std::size_t i = 0; i < rec.samples.size(); ++i) {
    const auto& f = rec.samples[i].specific_force;
    const auto& w = rec.samples[i].angular_rate;
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", rec.time[i], f.x(),
                  f.y(), f.z(), w.x(), w.y(), w.z());
    out << buf;
  }
  return p;
}

// Runs the tool; returns its exit code, stderr in *err.
int run(const std::string& args, std::string* err) {
  fs::create_directories(kDir);
  // One stderr file per test: ctest runs the tests in parallel.
  const std::string err_file =
      (kDir /
       (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".stderr"))
          .string();
  const int st = std::system((kTool + " -q " + args + " 2>" + err_file).c_str());
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  *err = ss.str();
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

TEST(Cli, WritesACalibrationTheLoaderAccepts) {
  lc::test::TiltTable c;
  c.duration = 30.0;
  const lc::test::Synthetic s = lc::test::make_tilt_table(c);
  const std::string csv = write_csv("good.csv", s.recording);
  const std::string out = (kDir / "good.yaml").string();
  fs::remove(out);
  std::string err;
  ASSERT_EQ(run("--imu " + csv + " --out " + out, &err), 0) << err;
  const lpv_tracker::io::CalibrationFile f = lpv_tracker::io::load_calibration_file(out);
  const lc::CalibrationResult r = lc::calibrate_pitch_filter(lc::read_imu_csv(csv));
  EXPECT_NEAR(f.r / r.r, 1.0, 1e-8);
  EXPECT_NEAR(f.q / r.q, 1.0, 1e-8);
  EXPECT_NEAR(f.initial_bias, r.initial_bias, 1e-10);
  ASSERT_TRUE(f.fit && f.standard_errors);
  EXPECT_EQ(f.fit->samples, s.recording.samples.size());
  EXPECT_TRUE(f.fit->identified);
  EXPECT_EQ(f.recording, csv);
}

TEST(Cli, UnseparableRecordingIsAnErrorAndWritesNothing) {
  lc::test::TiltTable c;
  c.duration = 30.0;
  c.gyro_noise_std = 0.0;  // q = 0: not identifiable (test_calibrate.cpp)
  const std::string csv = write_csv("perfect_gyro.csv", lc::test::make_tilt_table(c).recording);
  const std::string out = (kDir / "perfect_gyro.yaml").string();
  fs::remove(out);
  std::string err;
  EXPECT_EQ(run("--imu " + csv + " --out " + out, &err), 3);
  EXPECT_NE(err.find("q is not identified"), std::string::npos) << err;
  EXPECT_NE(err.find("not written"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
  // --force writes it, flagged.
  EXPECT_EQ(run("--imu " + csv + " --out " + out + " --force", &err), 0) << err;
  EXPECT_FALSE(lpv_tracker::io::load_calibration_file(out).fit->identified);
}

TEST(Cli, BadRecordingNamesTheFileAndLine) {
  fs::create_directories(kDir);
  const std::string csv = (kDir / "nan.csv").string();
  std::ofstream(csv) << "t,ax,ay,az,gx,gy,gz\n0,0,0,9.81,0,0,0\n0.01,0,nan,9.81,0,0,0\n";
  std::string err;
  EXPECT_EQ(run("--imu " + csv + " --out " + (kDir / "nan.yaml").string(), &err), 1);
  EXPECT_NE(err.find(csv + ": line 3 (sample 2): ay is nan"), std::string::npos) << err;
}

// Every floating option refuses NaN, infinities and values out of its range, naming the option
// (CLI11's Range and PositiveNumber let NaN through); nothing is written.
TEST(Cli, NonFiniteAndOutOfRangeNumbersAreRefusedNamingTheOption) {
  lc::test::TiltTable c;
  c.duration = 10.0;
  const std::string csv = write_csv("numbers.csv", lc::test::make_tilt_table(c).recording);
  const std::string out = (kDir / "numbers.yaml").string();
  const char* cases[][2] = {
      {"--skip", "nan"},          {"--skip", "inf"},       {"--skip", "-1"},
      {"--initial-q", "nan"},     {"--initial-q", "inf"},  {"--initial-r", "nan"},
      {"--initial-r", "1e300"},   {"--max-log-se", "nan"}, {"--max-period-deviation", "nan"},
      {"--max-log-se", "-inf"},
  };
  for (const auto& opt : cases) {
    fs::remove(out);
    std::string err;
    const int rc = run("--imu " + csv + " --out " + out + " " + opt[0] + " " + opt[1], &err);
    EXPECT_NE(rc, 0) << opt[0] << " " << opt[1];
    EXPECT_NE(err.find(opt[0]), std::string::npos) << opt[0] << " " << opt[1] << ": " << err;
    EXPECT_FALSE(fs::exists(out)) << opt[0] << " " << opt[1];
  }
}

TEST(Cli, SkippingTheWholeRecordingIsAnError) {
  lc::test::TiltTable c;
  c.duration = 10.0;
  const std::string csv = write_csv("skip_all.csv", lc::test::make_tilt_table(c).recording);
  const std::string out = (kDir / "skip_all.yaml").string();
  fs::remove(out);
  std::string err;
  EXPECT_EQ(run("--imu " + csv + " --out " + out + " --skip 20", &err), 1);
  EXPECT_NE(err.find("--skip: 20 s is not shorter than the recording"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
}
