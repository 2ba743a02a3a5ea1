// Calibration files: what lpv_calibrate writes, the strict loader reads back; the shipped
// example loads; bad files are errors naming the file and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "lpv_tracker/io/calibration_file.hpp"

namespace lio = lpv_tracker::io;
namespace fs = std::filesystem;

namespace {

std::string write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(LPV_TRACKER_BINARY_DIR) / "tests" / "calib_files";
  fs::create_directories(dir);
  const std::string p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}

void expect_error(const std::string& path, const std::string& key, const std::string& needle) {
  try {
    lio::load_calibration_file(path);
    ADD_FAILURE() << path << ": no error";
  } catch (const lio::ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

const char* const kMinimal = "kalman: {q: 2.5e-7, r: 1.2e-4, initial_bias: -0.015}\n";

}  // namespace

TEST(CalibrationFile, WrittenFileReadsBackExactlyEnough) {
  lio::CalibrationFile c;
  c.q = 4.2e-7;
  c.r = 1.0625e-4;
  c.initial_bias = -0.0148;
  c.standard_errors = lio::CalibrationStandardErrors{1e-7, 2e-6, 4e-4, 0.4, 0.02};
  lio::CalibrationFit f;
  f.log_likelihood = 16049.1;
  f.nis_mean = 1.0;
  f.nis_lower = 0.964;
  f.nis_upper = 1.037;
  f.nis_consistent = true;
  f.samples = 5799;
  f.innovations = 5798;
  f.sample_period = 0.01;
  f.duration = 57.98;
  f.iterations = 13;
  f.converged = true;
  f.identified = true;
  f.hessian = "numeric \"central\" differences";
  c.fit = f;
  c.recording = "out/rec/imu.csv";
  c.tool = "lpv_calibrate";
  const lio::CalibrationFile r =
      lio::load_calibration_file(write("roundtrip.yaml", lio::format_calibration_yaml(c)));
  EXPECT_DOUBLE_EQ(r.q, c.q);
  EXPECT_DOUBLE_EQ(r.r, c.r);
  EXPECT_DOUBLE_EQ(r.initial_bias, c.initial_bias);
  ASSERT_TRUE(r.standard_errors && r.fit);
  EXPECT_DOUBLE_EQ(r.standard_errors->log_q, 0.4);
  EXPECT_EQ(r.fit->samples, 5799u);
  EXPECT_TRUE(r.fit->identified);
  EXPECT_EQ(r.fit->hessian, f.hessian);
  EXPECT_EQ(r.recording, c.recording);
  const lpv_tracker::KalmanPitchConfig<double> k = r.apply_to({});
  EXPECT_DOUBLE_EQ(k.q, c.q);
  EXPECT_DOUBLE_EQ(k.r, c.r);
  EXPECT_DOUBLE_EQ(k.initial_bias, c.initial_bias);
}

TEST(CalibrationFile, ShippedExampleAndMinimalFileLoad) {
  const lio::CalibrationFile e = lio::load_calibration_file(std::string(LPV_TRACKER_SOURCE_DIR) +
                                                            "/config/calibration/example.yaml");
  EXPECT_GT(e.q, 0.0);
  EXPECT_GT(e.r, 0.0);
  ASSERT_TRUE(e.fit);
  EXPECT_TRUE(e.fit->identified);
  const lio::CalibrationFile m = lio::load_calibration_file(write("minimal.yaml", kMinimal));
  EXPECT_DOUBLE_EQ(m.initial_bias, -0.015);
  EXPECT_FALSE(m.fit);
  EXPECT_FALSE(m.standard_errors);
}

TEST(CalibrationFile, BadFilesNameTheKey) {
  expect_error(write("nokalman.yaml", "fit: {}\n"), "kalman", "missing required key");
  expect_error(write("unknown.yaml", std::string(kMinimal) + "extra: 1\n"), "extra", "unknown key");
  expect_error(write("negq.yaml", "kalman: {q: -1, r: 1e-4, initial_bias: 0}\n"), "kalman.q",
               "must be > 0");
  expect_error(write("nanr.yaml", "kalman: {q: 1e-6, r: .nan, initial_bias: 0}\n"), "kalman.r",
               "finite");
  expect_error(write("textbias.yaml", "kalman: {q: 1e-6, r: 1e-4, initial_bias: fast}\n"),
               "kalman.initial_bias", "must be a number");
  expect_error(write("nor.yaml", "kalman: {q: 1e-6, initial_bias: 0}\n"), "kalman.r",
               "missing required key");
  expect_error(write("badfit.yaml", std::string(kMinimal) + "fit: {nis_mean: 1}\n"),
               "fit.log_likelihood", "missing required key");
  expect_error(write("badbool.yaml",
                     std::string(kMinimal) +
                         "fit: {log_likelihood: 1, nis_mean: 1, nis_bounds_95: [0.9, 1.1], "
                         "nis_consistent: maybe, samples: 10, innovations: 9, sample_period: "
                         "0.01, duration: 0.09, iterations: 3, converged: true, identified: "
                         "true, hessian: numeric}\n"),
               "fit.nis_consistent", "true or false");
  expect_error(write("notmap.yaml", "- 1\n- 2\n"), "", "mapping");
}

// The mounting block (lpv_calibrate --fit mounting): written, read back, alone (the Kalman
// settings untouched) or beside a kalman block; bad values name their key.
TEST(CalibrationFile, MountingBlockRoundTripsAndAppliesAlone) {
  lio::CalibrationFile c;
  c.has_kalman = false;
  lio::MountingCalibration m;
  m.offsets = {0.0089, 0.0351, -0.0193};
  m.gyro_bias = {0.004, 0.0163, -0.0031};
  m.se_offsets = Eigen::Vector3d(2.4e-4, 1.9e-4, 1.8e-3);
  m.se_gyro_bias = Eigen::Vector3d(5.2e-4, 5.2e-4, 5.2e-4);
  lio::MountingFit f;
  f.gravity = 9.8104;
  f.accel_chi_square = 7.6;
  f.accel_dof = 7;
  f.accel_chi_square_bound = 18.5;
  f.gyro_chi_square = 3.7;
  f.gyro_dof = 9;
  f.gyro_chi_square_bound = 21.7;
  f.confidence = 0.99;
  f.consistent = true;
  f.identified = true;
  f.windows = 4;
  m.fit = f;
  c.mounting = m;
  const std::string text = lio::format_calibration_yaml(c);
  EXPECT_EQ(text.find("kalman:"), std::string::npos);
  const lio::CalibrationFile r = lio::load_calibration_file(write("mounting.yaml", text));
  EXPECT_FALSE(r.has_kalman);
  ASSERT_TRUE(r.mounting && r.mounting->fit && r.mounting->se_offsets);
  EXPECT_LT((r.mounting->offsets - m.offsets).norm(), 1e-12);
  EXPECT_LT((r.mounting->gyro_bias - m.gyro_bias).norm(), 1e-12);
  EXPECT_LT((*r.mounting->se_offsets - *m.se_offsets).norm(), 1e-12);
  EXPECT_EQ(r.mounting->fit->accel_dof, 7u);
  EXPECT_TRUE(r.mounting->fit->consistent);
  lpv_tracker::KalmanPitchConfig<double> base;
  base.q = 0.02;
  EXPECT_DOUBLE_EQ(r.apply_to(base).q, 0.02);  // no kalman block: unchanged
  const lpv_tracker::ImuCorrection<double> k = r.mounting->correction();
  EXPECT_LT((lpv_tracker::imu_mounting_offsets(k.rotation) - m.offsets).norm(), 1e-12);

  const lio::CalibrationFile both = lio::load_calibration_file(
      write("both.yaml", std::string(kMinimal) + "mounting: {offsets: [0, 0.035, 0], "
                                                 "gyro_bias: [0, 0, 0]}\n"));
  EXPECT_TRUE(both.has_kalman);
  EXPECT_DOUBLE_EQ(both.apply_to({}).q, 2.5e-7);
  ASSERT_TRUE(both.mounting);
  EXPECT_DOUBLE_EQ(both.mounting->offsets(1), 0.035);

  expect_error(write("m_nothing.yaml", "source: {tool: x}\n"), "kalman", "mounting or both");
  expect_error(write("m_bigoff.yaml", "mounting: {offsets: [0, 2, 0], gyro_bias: [0, 0, 0]}\n"),
               "mounting.offsets", "[-pi/2, pi/2]");
  expect_error(write("m_nobias.yaml", "mounting: {offsets: [0, 0, 0]}\n"), "mounting.gyro_bias",
               "missing required key");
  expect_error(write("m_fitnokalman.yaml",
                     "mounting: {offsets: [0, 0, 0], gyro_bias: [0, 0, 0]}\nfit: {}\n"),
               "fit", "kalman block");
  expect_error(write("m_negse.yaml",
                     "mounting: {offsets: [0, 0, 0], gyro_bias: [0, 0, 0], standard_errors: "
                     "{offsets: [0, -1, 0], gyro_bias: [0, 0, 0]}}\n"),
               "mounting.standard_errors.offsets", ">= 0");
}

TEST(CalibrationFile, ShippedMountingExampleLoads) {
  const lio::CalibrationFile m = lio::load_calibration_file(std::string(LPV_TRACKER_SOURCE_DIR) +
                                                            "/config/calibration/mounting.yaml");
  EXPECT_FALSE(m.has_kalman);
  ASSERT_TRUE(m.mounting && m.mounting->fit);
  EXPECT_TRUE(m.mounting->fit->identified);
  EXPECT_NEAR(m.mounting->offsets(1), 2.0 * 3.14159265358979323846 / 180.0, 0.2 * 3.14159265358979323846 / 180.0);
}
