// lpv_calibrate: R, q (eq. 25) and the initial gyro bias of the pitch Kalman filter from an IMU
// recording, by maximising the innovation likelihood (pitch_calibration.hpp).
//   lpv_calibrate --imu DIR/imu.csv --out calibration.yaml
// Exit codes: 0 written; 1 bad recording or options; 3 q and R not separable (nothing written
// unless --force).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "atomic_file.hpp"
#include "cli_checks.hpp"
#include "lpv_tracker/calibration/pitch_calibration.hpp"
#include "lpv_tracker/io/calibration_file.hpp"

namespace lc = lpv_tracker::calibration;
namespace lio = lpv_tracker::io;

namespace {

struct Args {
  std::string imu;
  std::string out;
  lc::ImuCsvOptions csv;
  lc::CalibrationOptions cal;
  double skip = 0.0;  ///< [s] dropped from the start (the robot's start-up)
  bool force = false;
  bool quiet = false;
};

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
      "likelihood of its innovations; writes a calibration YAML for lpv_sim --calibration."};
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
  app.add_flag("--force", a.force, "Write the file even when q and R are not separated");
  app.add_flag("-q,--quiet", a.quiet, "No summary on stdout");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lpv_calibrate: error: %s\n", e.what());
    return 1;
  }
}
