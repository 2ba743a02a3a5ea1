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
