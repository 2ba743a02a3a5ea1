// Strict loader and writer of pitch-filter calibration files (calibration_file.hpp).
#include "lpv_tracker/io/calibration_file.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "strict_yaml_reader.hpp"

namespace lpv_tracker {
namespace io {
namespace {

bool boolean(const detail::StrictReader& rd, const YAML::Node& n, const std::string& key) {
  if (n.IsScalar() && n.Tag() != "!") {
    if (n.Scalar() == "true") return true;
    if (n.Scalar() == "false") return false;
  }
  rd.fail(n, key, "must be true or false");
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  // Near +-DBL_MAX ten digits round up past it and would read back as an overflow.
  if (!std::isfinite(std::strtod(buf, nullptr))) std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A double-quoted YAML string: backslash, quote and control characters escaped (a raw line
// break inside double quotes would read back as a space).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02x", u);
      out += esc;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

constexpr double kPi = 3.14159265358979323846;

MountingCalibration read_mounting(const detail::StrictReader& rd, const YAML::Node& m) {
  rd.check_keys(m, "mounting", {"offsets", "gyro_bias"}, {"standard_errors", "fit"});
  MountingCalibration c;
  c.offsets = rd.vector<3>(m["offsets"], "mounting.offsets");
  for (int k = 0; k < 3; ++k)
    if (!(std::fabs(c.offsets(k)) <= kPi / 2))
      rd.fail(m["offsets"], "mounting.offsets", "each offset must be in [-pi/2, pi/2] [rad]");
  c.gyro_bias = rd.vector<3>(m["gyro_bias"], "mounting.gyro_bias");
  for (int k = 0; k < 3; ++k)
    if (!(std::fabs(c.gyro_bias(k)) <= 10.0))
      rd.fail(m["gyro_bias"], "mounting.gyro_bias", "each axis must be in [-10, 10] [rad/s]");
  if (rd.has(m, "standard_errors")) {
    const YAML::Node s = m["standard_errors"];
    rd.check_keys(s, "mounting.standard_errors", {"offsets", "gyro_bias"});
    c.se_offsets = rd.vector<3>(s["offsets"], "mounting.standard_errors.offsets");
    c.se_gyro_bias = rd.vector<3>(s["gyro_bias"], "mounting.standard_errors.gyro_bias");
    if (c.se_offsets->minCoeff() < 0.0)
      rd.fail(s["offsets"], "mounting.standard_errors.offsets", "must be >= 0 [rad]");
    if (c.se_gyro_bias->minCoeff() < 0.0)
      rd.fail(s["gyro_bias"], "mounting.standard_errors.gyro_bias", "must be >= 0 [rad/s]");
  }
  if (rd.has(m, "fit")) {
    const YAML::Node f = m["fit"];
    rd.check_keys(f, "mounting.fit",
                  {"gravity", "accel_chi_square", "accel_dof", "accel_chi_square_bound",
                   "gyro_chi_square", "gyro_dof", "gyro_chi_square_bound", "confidence",
                   "consistent", "identified", "windows"});
    MountingFit fit;
    const std::string p = "mounting.fit.";
    fit.gravity = rd.positive(f["gravity"], p + "gravity");
    fit.accel_chi_square = rd.non_negative(f["accel_chi_square"], p + "accel_chi_square");
    fit.accel_dof = rd.unsigned_integer(f["accel_dof"], p + "accel_dof");
    fit.accel_chi_square_bound =
        rd.non_negative(f["accel_chi_square_bound"], p + "accel_chi_square_bound");
    fit.gyro_chi_square = rd.non_negative(f["gyro_chi_square"], p + "gyro_chi_square");
    fit.gyro_dof = rd.unsigned_integer(f["gyro_dof"], p + "gyro_dof");
    fit.gyro_chi_square_bound =
        rd.non_negative(f["gyro_chi_square_bound"], p + "gyro_chi_square_bound");
    fit.confidence = rd.positive(f["confidence"], p + "confidence");
    if (!(fit.confidence < 1.0)) rd.fail(f["confidence"], p + "confidence", "must be in (0, 1)");
    fit.consistent = boolean(rd, f["consistent"], p + "consistent");
    fit.identified = boolean(rd, f["identified"], p + "identified");
    fit.windows = rd.unsigned_integer(f["windows"], p + "windows");
    c.fit = fit;
  }
  return c;
}

std::string vec(const Eigen::Vector3d& v) {
  return "[" + num(v(0)) + ", " + num(v(1)) + ", " + num(v(2)) + "]";
}

}  // namespace

CalibrationFile load_calibration_file(const std::string& path) {
  const detail::StrictReader rd(path);
  const YAML::Node root = rd.load_root();
  rd.check_keys(root, "", {}, {"kalman", "mounting", "standard_errors", "fit", "source"});
  CalibrationFile c;
  c.file = path;
  c.has_kalman = rd.has(root, "kalman");
  if (!c.has_kalman && !rd.has(root, "mounting"))
    rd.fail(root, "kalman", "missing required key (a calibration needs kalman, mounting or both)");
  if (!c.has_kalman && (rd.has(root, "standard_errors") || rd.has(root, "fit")))
    rd.fail(root, rd.has(root, "fit") ? "fit" : "standard_errors",
            "belongs to a kalman block, which is missing");

  if (c.has_kalman) {
    const YAML::Node k = root["kalman"];
    rd.check_keys(k, "kalman", {"q", "r", "initial_bias"});
    c.q = rd.positive(k["q"], "kalman.q");
    c.r = rd.positive(k["r"], "kalman.r");
    c.initial_bias = rd.number(k["initial_bias"], "kalman.initial_bias");
  }
  if (rd.has(root, "mounting")) c.mounting = read_mounting(rd, root["mounting"]);

  if (rd.has(root, "standard_errors")) {
    const YAML::Node s = root["standard_errors"];
    rd.check_keys(s, "standard_errors", {"q", "r", "initial_bias", "log_q", "log_r"});
    CalibrationStandardErrors se;
    se.q = rd.non_negative(s["q"], "standard_errors.q");
    se.r = rd.non_negative(s["r"], "standard_errors.r");
    se.initial_bias = rd.non_negative(s["initial_bias"], "standard_errors.initial_bias");
    se.log_q = rd.non_negative(s["log_q"], "standard_errors.log_q");
    se.log_r = rd.non_negative(s["log_r"], "standard_errors.log_r");
    c.standard_errors = se;
  }

  if (rd.has(root, "fit")) {
    const YAML::Node f = root["fit"];
    rd.check_keys(
        f, "fit",
        {"log_likelihood", "nis_mean", "nis_bounds_95", "nis_consistent", "samples", "innovations",
         "sample_period", "duration", "iterations", "converged", "identified", "hessian"});
    CalibrationFit fit;
    fit.log_likelihood = rd.number(f["log_likelihood"], "fit.log_likelihood");
    fit.nis_mean = rd.non_negative(f["nis_mean"], "fit.nis_mean");
    const Eigen::Vector2d b = rd.vector<2>(f["nis_bounds_95"], "fit.nis_bounds_95");
    if (!(b(0) >= 0.0 && b(0) <= b(1)))
      rd.fail(f["nis_bounds_95"], "fit.nis_bounds_95",
              "must be [lower, upper], 0 <= lower <= upper");
    fit.nis_lower = b(0);
    fit.nis_upper = b(1);
    fit.nis_consistent = boolean(rd, f["nis_consistent"], "fit.nis_consistent");
    fit.samples = rd.unsigned_integer(f["samples"], "fit.samples");
    fit.innovations = rd.unsigned_integer(f["innovations"], "fit.innovations");
    fit.sample_period = rd.positive(f["sample_period"], "fit.sample_period");
    fit.duration = rd.non_negative(f["duration"], "fit.duration");
    fit.iterations = rd.unsigned_integer(f["iterations"], "fit.iterations");
    fit.converged = boolean(rd, f["converged"], "fit.converged");
    fit.identified = boolean(rd, f["identified"], "fit.identified");
    fit.hessian = rd.string(f["hessian"], "fit.hessian");
    c.fit = fit;
  }

  if (rd.has(root, "source")) {
    const YAML::Node s = root["source"];
    rd.check_keys(s, "source", {}, {"recording", "tool"});
    if (rd.has(s, "recording")) c.recording = rd.string(s["recording"], "source.recording");
    if (rd.has(s, "tool")) c.tool = rd.string(s["tool"], "source.tool");
  }

  try {
    c.apply_to(KalmanPitchConfig<double>{}).validate();
  } catch (const std::invalid_argument& e) {
    const auto [field, why] = detail::split_validate_message(e.what(), "KalmanPitchConfig.");
    rd.fail(field.empty() ? std::string("kalman") : "kalman." + field, why);
  }
  return c;
}

std::string format_calibration_yaml(const CalibrationFile& c) {
  std::string y;
  if (c.has_kalman) {
    y += "# Pitch-filter calibration (eqs. 23-25): lpv_sim --calibration FILE uses kalman.*.\n";
    y += "kalman:\n";
    y += "  q: " + num(c.q) + "  # process-noise scale of eq. (25), Q = q diag(Ts^2/2, Ts)\n";
    y += "  r: " + num(c.r) + "  # R = Var(eta_a) [rad^2]\n";
    y += "  initial_bias: " + num(c.initial_bias) + "  # gyro bias, paper sign [rad/s]\n";
  }
  if (c.mounting) {
    const MountingCalibration& m = *c.mounting;
    y += "# IMU mounting (lpv_calibrate --fit mounting): the estimators take every sample into\n";
    y += "# the body's axes, f_b = R_bs f, w_b = R_bs (w - gyro_bias) (lpv_sim --calibration).\n";
    y += "mounting:\n";
    y += "  offsets: " + vec(m.offsets) + "  # roll, pitch, yaw of the IMU on the body [rad]\n";
    y += "  gyro_bias: " + vec(m.gyro_bias) + "  # IMU axes [rad/s]\n";
    if (m.se_offsets && m.se_gyro_bias) {
      y += "  standard_errors:  # one sigma, ceres::Covariance / least squares\n";
      y += "    offsets: " + vec(*m.se_offsets) + "  # [rad]\n";
      y += "    gyro_bias: " + vec(*m.se_gyro_bias) + "  # [rad/s]\n";
    }
    if (m.fit) {
      const MountingFit& f = *m.fit;
      y += "  fit:\n";
      y += "    gravity: " + num(f.gravity) + "  # fitted |g| [m/s^2]\n";
      y += "    accel_chi_square: " + num(f.accel_chi_square) + "\n";
      y += "    accel_dof: " + std::to_string(f.accel_dof) + "\n";
      y += "    accel_chi_square_bound: " + num(f.accel_chi_square_bound) + "\n";
      y += "    gyro_chi_square: " + num(f.gyro_chi_square) + "\n";
      y += "    gyro_dof: " + std::to_string(f.gyro_dof) + "\n";
      y += "    gyro_chi_square_bound: " + num(f.gyro_chi_square_bound) + "\n";
      y += "    confidence: " + num(f.confidence) + "  # of the chi-square bounds\n";
      y += std::string("    consistent: ") + (f.consistent ? "true" : "false") + "\n";
      y += std::string("    identified: ") + (f.identified ? "true" : "false") + "\n";
      y += "    windows: " + std::to_string(f.windows) + "\n";
    }
  }
  if (c.standard_errors) {
    const CalibrationStandardErrors& s = *c.standard_errors;
    y += "standard_errors:  # one sigma, from the inverse Hessian of -log-likelihood\n";
    y += "  q: " + num(s.q) + "\n";
    y += "  r: " + num(s.r) + "  # [rad^2]\n";
    y += "  initial_bias: " + num(s.initial_bias) + "  # [rad/s]\n";
    y += "  log_q: " + num(s.log_q) + "\n";
    y += "  log_r: " + num(s.log_r) + "\n";
  }
  if (c.fit) {
    const CalibrationFit& f = *c.fit;
    y += "fit:\n";
    y += "  log_likelihood: " + num(f.log_likelihood) + "  # [nats]\n";
    y += "  nis_mean: " + num(f.nis_mean) + "  # 1 for a consistent filter\n";
    y += "  nis_bounds_95: [" + num(f.nis_lower) + ", " + num(f.nis_upper) + "]  # chi-square\n";
    y += std::string("  nis_consistent: ") + (f.nis_consistent ? "true" : "false") + "\n";
    y += "  samples: " + std::to_string(f.samples) + "\n";
    y += "  innovations: " + std::to_string(f.innovations) + "\n";
    y += "  sample_period: " + num(f.sample_period) + "  # [s]\n";
    y += "  duration: " + num(f.duration) + "  # [s]\n";
    y += "  iterations: " + std::to_string(f.iterations) + "\n";
    y += std::string("  converged: ") + (f.converged ? "true" : "false") + "\n";
    y += std::string("  identified: ") + (f.identified ? "true" : "false") + "\n";
    y += "  hessian: " + quoted(f.hessian) + "\n";
  }
  if (!c.recording.empty() || !c.tool.empty()) {
    y += "source:\n";
    if (!c.recording.empty()) y += "  recording: " + quoted(c.recording) + "\n";
    if (!c.tool.empty()) y += "  tool: " + quoted(c.tool) + "\n";
  }
  return y;
}

}  // namespace io
}  // namespace lpv_tracker
