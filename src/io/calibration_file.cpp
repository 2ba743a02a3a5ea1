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

}  // namespace

CalibrationFile load_calibration_file(const std::string& path) {
  const detail::StrictReader rd(path);
  const YAML::Node root = rd.load_root();
  rd.check_keys(root, "", {"kalman"}, {"standard_errors", "fit", "source"});
  CalibrationFile c;
  c.file = path;

  const YAML::Node k = root["kalman"];
  rd.check_keys(k, "kalman", {"q", "r", "initial_bias"});
  c.q = rd.positive(k["q"], "kalman.q");
  c.r = rd.positive(k["r"], "kalman.r");
  c.initial_bias = rd.number(k["initial_bias"], "kalman.initial_bias");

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
  y += "# Pitch-filter calibration (eqs. 23-25): lpv_sim --calibration FILE uses kalman.*.\n";
  y += "kalman:\n";
  y += "  q: " + num(c.q) + "  # process-noise scale of eq. (25), Q = q diag(Ts^2/2, Ts)\n";
  y += "  r: " + num(c.r) + "  # R = Var(eta_a) [rad^2]\n";
  y += "  initial_bias: " + num(c.initial_bias) + "  # gyro bias, paper sign [rad/s]\n";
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
