// lpv_calibrate: from an IMU recording,
//  --fit pitch (default): R, q (eq. 25) and the initial gyro bias of the pitch Kalman filter, by
//    maximising the innovation likelihood (pitch_calibration.hpp);
//      lpv_calibrate --imu DIR/imu.csv --out calibration.yaml
//  --fit mounting: the IMU's mounting offsets (roll, pitch, yaw) and 3-axis gyro bias from
//    quasi-static windows (mounting_calibration.hpp);
//      lpv_calibrate --fit mounting --imu DIR/imu.csv --window 3:13:level
//          --window 18:34:fall-line --window 46:60:reverse:2 --out mounting.yaml
// Exit codes: 0 written; 1 bad recording or options; 3 not identified (q and R not separable;
// an offset not observable or poorly determined); 4 (mounting) the residual chi-square
// rejects the model. Nothing is written on 3 or 4 unless --force.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "atomic_file.hpp"
#include "cli_checks.hpp"
#include "lpv_tracker/calibration/mounting_calibration.hpp"
#include "lpv_tracker/calibration/pitch_calibration.hpp"
#include "lpv_tracker/io/calibration_file.hpp"

namespace lc = lpv_tracker::calibration;
namespace lio = lpv_tracker::io;

namespace {

struct Args {
  std::string fit = "pitch";
  std::vector<std::string> windows;  ///< --window T0:T1:GROUND
  lc::MountingOptions mounting;
  std::string keep_kalman;  ///< a calibration file whose kalman block is copied (mounting)
  std::string imu;
  std::string out;
  lc::ImuCsvOptions csv;
  lc::CalibrationOptions cal;
  double skip = 0.0;  ///< [s] dropped from the start (the robot's start-up)
  bool force = false;
  bool quiet = false;
};

constexpr double kDeg = 180.0 / 3.14159265358979323846;

int run_mounting(const Args& a, const lc::ImuRecording& rec) {
  std::vector<lc::RestWindow> windows;
  for (const std::string& w : a.windows) {
    try {
      windows.push_back(lc::parse_rest_window(w));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--window ") + e.what());
    }
  }
  const lc::MountingResult r = lc::calibrate_mounting(rec, windows, a.mounting);
  if (!a.quiet) {
    std::printf("%s: %zu windows, Ts = %.6g s\n", a.imu.c_str(), r.windows.size(), rec.period);
    static const char* const kName[3] = {"roll ", "pitch", "yaw  "};
    for (int k = 0; k < 3; ++k)
      std::printf("  mounting %s = %+.4f deg  (+- %.4f)%s\n", kName[k], r.offsets(k) * kDeg,
                  r.se_offsets(k) * kDeg, r.observable[k] ? "" : "  NOT OBSERVABLE");
    std::printf("  gyro bias     = [%+.6f, %+.6f, %+.6f] rad/s  (+- %.2g, %.2g, %.2g)\n",
                r.gyro_bias(0), r.gyro_bias(1), r.gyro_bias(2), r.se_gyro_bias(0),
                r.se_gyro_bias(1), r.se_gyro_bias(2));
    std::printf("  |g| = %.5f m/s^2; chi-square accel %.3f (%d dof, bound %.3f), gyro %.3f (%d "
                "dof, bound %.3f); %.3f s\n",
                r.gravity, r.accel_chi_square, r.accel_dof, r.accel_chi_square_bound,
                r.gyro_chi_square, r.gyro_dof, r.gyro_chi_square_bound, r.wall_time_s);
    for (std::size_t i = 0; i < r.windows.size(); ++i)
      std::printf("  window %zu [%g, %g] s: %zu samples, tilt roll %+.3f pitch %+.3f deg, "
                  "chi-square %.3f\n",
                  i + 1, r.windows[i].start, r.windows[i].end, r.windows[i].samples,
                  r.windows[i].roll * kDeg, r.windows[i].pitch * kDeg, r.windows[i].chi_square);
  }
  for (const std::string& w : r.problems)
    std::fprintf(stderr, "lpv_calibrate: error: %s: %s\n", a.imu.c_str(), w.c_str());
  for (const std::string& w : r.warnings)
    std::fprintf(stderr, "lpv_calibrate: warning: %s: %s\n", a.imu.c_str(), w.c_str());
  const bool rejected = r.accel_dof > 0 && r.gyro_dof > 0 && !r.consistent;
  if ((!r.identified || rejected) && !a.force) {
    std::fprintf(stderr, "lpv_calibrate: %s not written (--force writes it anyway)\n",
                 a.out.c_str());
    return r.identified ? 4 : 3;
  }
  lio::CalibrationFile c;
  if (!a.keep_kalman.empty()) {
    c = lio::load_calibration_file(a.keep_kalman);
    c.file.clear();
  } else {
    c.has_kalman = false;
  }
  lio::MountingCalibration m;
  m.offsets = r.offsets;
  m.gyro_bias = r.gyro_bias;
  if (r.se_offsets.allFinite()) {
    m.se_offsets = r.se_offsets;
    m.se_gyro_bias = r.se_gyro_bias;
  }
  lio::MountingFit fit;
  fit.gravity = r.gravity;
  fit.accel_chi_square = r.accel_chi_square;
  fit.accel_dof = std::uint64_t(std::max(0, r.accel_dof));
  fit.accel_chi_square_bound = r.accel_chi_square_bound;
  fit.gyro_chi_square = r.gyro_chi_square;
  fit.gyro_dof = std::uint64_t(std::max(0, r.gyro_dof));
  fit.gyro_chi_square_bound = r.gyro_chi_square_bound;
  fit.confidence = a.mounting.confidence;
  fit.consistent = r.consistent;
  fit.identified = r.identified;
  fit.windows = r.windows.size();
  m.fit = fit;
  c.mounting = m;
  c.recording = a.imu;
  c.tool = "lpv_calibrate --fit mounting";
  lpv_tracker::apps::write_file_atomically(a.out, lio::format_calibration_yaml(c));
  if (!a.quiet) std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

int run(const Args& a) {
  lc::ImuRecording rec = lc::read_imu_csv(a.imu, a.csv);
  if (a.skip > 0.0) {
    const double span = rec.time.back() - rec.time.front();
    if (!(a.skip < span)) {
      char why[160];
      std::snprintf(why, sizeof why, "--skip: %g s is not shorter than the recording (%g s)",
                    a.skip, span);
      throw std::invalid_argument(why);
    }
    const double t0 = rec.time.front() + a.skip;
    std::size_t k = 0;
    while (k < rec.time.size() && rec.time[k] < t0 - 1e-9) ++k;
    rec.time.erase(rec.time.begin(), rec.time.begin() + std::ptrdiff_t(k));
    rec.samples.erase(rec.samples.begin(), rec.samples.begin() + std::ptrdiff_t(k));
    char note[64];
    std::snprintf(note, sizeof note, " (after --skip %g s)", a.skip);
    rec.file += note;
    lc::check_recording(rec, a.csv);  // still long enough; the period of what is left
  }
  if (a.fit == "mounting") return run_mounting(a, rec);
  if (!a.windows.empty() || !a.keep_kalman.empty())
    throw std::invalid_argument("--window and --keep-kalman need --fit mounting");
  const lc::CalibrationResult r = lc::calibrate_pitch_filter(rec, a.cal);

  if (!a.quiet) {
    std::printf("%s: %zu samples, Ts = %.6g s (%.1f s)\n", a.imu.c_str(), r.samples, r.period,
                r.duration);
    std::printf("  R            = %.6g rad^2  (+- %.3g, sigma %.4g rad)\n", r.r, r.se_r,
                std::sqrt(r.r));
    std::printf("  q            = %.6g        (+- %.3g)\n", r.q, r.se_q);
    std::printf("  initial_bias = %.6g rad/s  (+- %.3g)\n", r.initial_bias, r.se_initial_bias);
    std::printf("  log-likelihood %.6f, mean NIS %.4f in [%.4f, %.4f], %d iterations, %.3f s\n",
                r.log_likelihood, r.nis_mean, r.nis_bounds.lower, r.nis_bounds.upper, r.iterations,
                r.wall_time_s);
  }
  for (const std::string& w : r.problems)
    std::fprintf(stderr, "lpv_calibrate: error: %s: %s\n", a.imu.c_str(), w.c_str());
  for (const std::string& w : r.warnings)
    std::fprintf(stderr, "lpv_calibrate: warning: %s: %s\n", a.imu.c_str(), w.c_str());
  if (!r.identified && !a.force) {
    std::fprintf(stderr, "lpv_calibrate: %s not written (--force writes it anyway)\n",
                 a.out.c_str());
    return 3;
  }

  lio::CalibrationFile c;
  c.q = r.q;
  c.r = r.r;
  c.initial_bias = r.initial_bias;
  lio::CalibrationStandardErrors se;
  se.q = r.se_q;
  se.r = r.se_r;
  se.initial_bias = r.se_initial_bias;
  se.log_q = r.se_log_q;
  se.log_r = r.se_log_r;
  if (std::isfinite(se.q) && std::isfinite(se.r) && std::isfinite(se.initial_bias))
    c.standard_errors = se;
  lio::CalibrationFit fit;
  fit.log_likelihood = r.log_likelihood;
  fit.nis_mean = r.nis_mean;
  fit.nis_lower = r.nis_bounds.lower;
  fit.nis_upper = r.nis_bounds.upper;
  fit.nis_consistent = r.nis_consistent;
  fit.samples = r.samples;
  fit.innovations = r.innovations;
  fit.sample_period = r.period;
  fit.duration = r.duration;
  fit.iterations = std::uint64_t(r.iterations);
  fit.converged = r.converged;
  fit.identified = r.identified;
  fit.hessian = "numeric: central differences of the exact AutoDiff gradient in (log R, log q, b0)";
  c.fit = fit;
  c.recording = a.imu;
  c.tool = "lpv_calibrate";
  lpv_tracker::apps::write_file_atomically(a.out, lio::format_calibration_yaml(c));
  if (!a.quiet) std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{
      "lpv_calibrate: estimates the pitch Kalman filter's R = Var(eta_a) [rad^2], process-noise "
      "scale q (eq. 25) and initial gyro bias [rad/s] from an IMU recording by maximising the "
      "likelihood of its innovations (--fit pitch), or the IMU's mounting offsets and 3-axis "
      "gyro bias from quasi-static windows (--fit mounting); writes a calibration YAML for "
      "lpv_sim --calibration."};
  app.add_option("--fit", a.fit, "What to estimate: pitch (the Kalman filter) or mounting")
      ->check(CLI::IsMember({"pitch", "mounting"}))
      ->capture_default_str();
  app.add_option("--window", a.windows,
                 "(mounting) A quasi-static window T0:T1:GROUND [s] (at rest, or straight at "
                 "constant speed on a plane); GROUND: level | known:PITCH_DEG:ROLL_DEG | "
                 "fall-line | free | reverse:K (window K turned by 180 deg on the same plane) | "
                 "same:K (at window K's tilt); repeat per window")
      ->take_all();
  app.add_option("--gyro-bias-random-walk", a.mounting.gyro_bias_random_walk,
                 "(mounting) Gyro bias random walk [rad/s/sqrt(s)] (0: a constant bias)")
      ->check(lpv_tracker::apps::finite_in(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--block-seconds", a.mounting.block_seconds,
                 "(mounting) Block length of the batch means that estimate the noise [s]")
      ->check(lpv_tracker::apps::finite_in(1e-3, 100.0))
      ->capture_default_str();
  app.add_option("--min-window-seconds", a.mounting.min_window_seconds,
                 "(mounting) Shortest window [s] (at least 2 blocks)")
      ->check(lpv_tracker::apps::finite_in(1e-3, 1e6))
      ->capture_default_str();
  app.add_option("--confidence", a.mounting.confidence,
                 "(mounting) Confidence of the chi-square consistency checks")
      ->check(lpv_tracker::apps::finite_in(0.5 + 1e-9, 1.0 - 1e-9))
      ->capture_default_str();
  app.add_option("--keep-kalman", a.keep_kalman,
                 "(mounting) Copy the kalman block of this lpv_calibrate file into --out")
      ->check(CLI::ExistingFile);
  app.add_option("--imu", a.imu, "imu.csv as lpv_sim writes it (t,ax,ay,az,gx,gy,gz)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", a.out, "Calibration YAML to write (atomically)")->required();
  app.add_option("--skip", a.skip,
                 "Drop the first SECONDS of the recording (e.g. the robot's start-up, whose "
                 "accelerations the filter's model does not have) [s]")
      ->check(lpv_tracker::apps::finite_in(0.0, lpv_tracker::apps::kMaxSkip));
  app.add_option("--max-period-deviation", a.csv.max_period_deviation,
                 "Largest allowed relative deviation of a time step from the median period")
      ->check(lpv_tracker::apps::finite_in(1e-6, 0.5))
      ->capture_default_str();
  app.add_option("--min-samples", a.csv.min_samples, "Shortest usable recording [samples]")
      ->check(CLI::Range(3, 1000000000))
      ->capture_default_str();
  app.add_option("--initial-q", a.cal.initial_q, "Start value of q")
      ->check(lpv_tracker::apps::finite_in(lpv_tracker::apps::kKalmanQ.lo,
                                           lpv_tracker::apps::kKalmanQ.hi))
      ->capture_default_str();
  app.add_option("--initial-r", a.cal.initial_r,
                 "Start value of R [rad^2] (default: from the accelerometer pitch)")
      ->check(lpv_tracker::apps::finite_in(lpv_tracker::apps::kKalmanR.lo,
                                           lpv_tracker::apps::kKalmanR.hi));
  app.add_option("--max-log-se", a.cal.max_log_standard_error,
                 "Standard error of log q or log R above which q and R count as not separated")
      ->check(lpv_tracker::apps::finite_in(1e-6, 100.0))
      ->capture_default_str();
  app.add_flag("--force", a.force,
               "Write the file even when not identified (exit 3) or, for a mounting, "
               "inconsistent (exit 4)");
  app.add_flag("-q,--quiet", a.quiet, "No summary on stdout");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lpv_calibrate: error: %s\n", e.what());
    return 1;
  }
}
