// lpv_calibrate end to end: exit codes 0 (written), 1 (bad recording), 3 (q and R not
// separated, nothing written), and the file it writes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <fstream>
#include <sstream>
#include <string>

#include "calib_test_support.hpp"
#include "lpv_tracker/imu_mounting.hpp"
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

namespace {

// Three 20 s poses at 100 Hz with 1 s of turning between them: level, 10 deg up the fall
// line, 10 deg down it; the IMU mounted `pitch_deg` nose up on the body (and moved by
// `moved_deg` for the last pose).
lc::ImuRecording mounted_recording(double pitch_deg, double moved_deg = 0.0) {
  lc::ImuRecording rec;
  rec.file = "mounted";
  std::mt19937_64 rng(5);
  std::normal_distribution<double> N(0.0, 1.0);
  const double kPi = 3.14159265358979323846, g = 9.81, slope = 10.0 * kPi / 180.0;
  const double tilt[3] = {0.0, slope, -slope};
  double t = 0.0;
  for (int p = 0; p < 3; ++p) {
    const double m = (pitch_deg + (p == 2 ? moved_deg : 0.0)) * kPi / 180.0;
    const Eigen::Matrix3d R = lpv_tracker::imu_mounting_rotation(0.0, m, 0.0);
    const Eigen::Vector3d u(std::sin(tilt[p]), 0.0, std::cos(tilt[p]));
    for (int k = 0; k < 2100; ++k, t += 0.01) {
      lpv_tracker::ImuSample<double> x;
      const bool turning = k >= 2000;
      x.specific_force = g * (R.transpose() * u) + 0.15 * Eigen::Vector3d(N(rng), N(rng), N(rng));
      x.angular_rate = Eigen::Vector3d(0.0, 0.01, turning ? 3.0 : 0.0) +
                       0.002 * Eigen::Vector3d(N(rng), N(rng), N(rng));
      rec.time.push_back(t);
      rec.samples.push_back(x);
    }
  }
  return rec;
}

const std::string kWindows =
    " --fit mounting --window 1:19:level --window 22:40:fall-line --window 43:61:reverse:2";

}  // namespace

// --fit mounting: exit 0 and a mounting block the loader reads (2 deg recovered), exit 3 when
// the windows cannot show an offset, exit 4 when the chi-square rejects the recording.
TEST(Cli, MountingFitWritesOrRefuses) {
  const std::string csv = write_csv("mounted.csv", mounted_recording(2.0));
  const std::string out = (kDir / "mounted.yaml").string();
  fs::remove(out);
  std::string err;
  ASSERT_EQ(run("--imu " + csv + " --out " + out + kWindows, &err), 0) << err;
  const lpv_tracker::io::CalibrationFile f = lpv_tracker::io::load_calibration_file(out);
  EXPECT_FALSE(f.has_kalman);
  ASSERT_TRUE(f.mounting && f.mounting->fit && f.mounting->se_offsets);
  EXPECT_NEAR(f.mounting->offsets(1) * 180.0 / 3.14159265358979323846, 2.0, 0.05);
  EXPECT_NEAR(f.mounting->gyro_bias(1), 0.01, 1e-4);
  EXPECT_TRUE(f.mounting->fit->consistent);

  const std::string one = (kDir / "one.yaml").string();
  fs::remove(one);
  EXPECT_EQ(run("--imu " + csv + " --out " + one + " --fit mounting --window 1:19:level", &err), 3);
  EXPECT_NE(err.find("yaw offset is not observable"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(one));

  const std::string moved_csv = write_csv("moved.csv", mounted_recording(2.0, 0.5));
  const std::string moved = (kDir / "moved.yaml").string();
  fs::remove(moved);
  EXPECT_EQ(run("--imu " + moved_csv + " --out " + moved + kWindows +
                    " --window 63:62.5:same:1",
                &err),
            1);  // a bad window: named
  EXPECT_NE(err.find("window 4"), std::string::npos) << err;
  const std::string both = kWindows;  // the reverse window's mounting moved by 0.5 deg
  EXPECT_EQ(run("--imu " + moved_csv + " --out " + moved + both, &err), 4);
  EXPECT_NE(err.find("inconsistent with the model"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(moved));
  EXPECT_EQ(run("--imu " + moved_csv + " --out " + moved + both + " --force", &err), 0) << err;
  EXPECT_FALSE(lpv_tracker::io::load_calibration_file(moved).mounting->fit->consistent);
  EXPECT_EQ(run("--imu " + csv + " --out " + out + " --window 1:19:level", &err), 1);
  EXPECT_NE(err.find("--window and --keep-kalman need --fit mounting"), std::string::npos) << err;
}

