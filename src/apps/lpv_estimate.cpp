// lpv_estimate: runs one of the wiring layer's estimators over a recorded imu.csv (e.g. a
// converted external dataset, lpv-broad-eval) and writes its roll and pitch per sample.
//   lpv_estimate --imu FILE --estimator kf|accel|gyro|inclination --out DIR [--kalman-q Q]
//                [--kalman-r R]
// Writes DIR/estimate.csv and DIR/estimate.json as one set (output_set.hpp, docs/outputs.md).
// kf, accel and gyro are pitch-only (2-state): one instance runs on the IMU's x axis, a second on
// its y axis, and the two tilts give roll and pitch (tilt_from_axis_pitches.hpp). inclination
// (inclination_filter.hpp) gives roll and pitch itself, without odometry (a recording has none);
// its status is written in both status columns.
// Exit codes: 0 written; 1 bad recording or options; 130/143 SIGINT/SIGTERM (nothing written);
// CLI11's >= 100 for a bad command line.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli_checks.hpp"
#include "lpv_tracker/calibration/pitch_calibration.hpp"
#include "lpv_tracker/sim/wiring.hpp"
#include "output_set.hpp"
#include "tilt_from_axis_pitches.hpp"

namespace lt = lpv_tracker;
namespace lc = lpv_tracker::calibration;
namespace ls = lpv_tracker::sim;

namespace {

struct Args {
  std::string imu;
  std::string estimator = "kf";
  std::string out;
  std::optional<double> kalman_q;
  std::optional<double> kalman_r;
  bool quiet = false;
};

ls::EstimatorSpec estimator_spec(const Args& a) {
  ls::EstimatorSpec spec;
  if (a.kalman_q) spec.kalman.q = *a.kalman_q;
  if (a.kalman_r) spec.kalman.r = *a.kalman_r;
  // A recording of the IMU alone: no robot around it, so no lever arm (imu_position at the
  // axle's height puts the IMU at the reference point of own_acceleration()).
  spec.inclination.imu_position = lt::Vector3<double>(0.0, 0.0, spec.inclination.axle_height);
  // No known initial pitch: every estimator starts from the first sample. imu_correction stays
  // the identity: the y-axis instance is fed the turned sample, which a mounting rotation applied
  // inside Estimators::update would not commute with.
  return spec;
}

std::string format_row(double t, const lt::apps::RollPitch& rp, lt::EstimatorStatus sx,
                       lt::EstimatorStatus sy) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%s,%s\n", t, rp.roll, rp.pitch,
                lt::to_string(sx), lt::to_string(sy));
  return buf;
}

// The --estimator names accepted: lpv_sim's without truth (a recording has no true attitude).
constexpr const char* kAcceptedEstimators[] = {"kf", "accel", "gyro", "inclination"};

int run(const Args& a) {
  if (a.estimator == "truth")
    throw ls::SpecError("estimator", "truth needs the plant's true pitch; a recording has none "
                                     "(choose kf, accel, gyro or inclination)");
  if (std::find(std::begin(kAcceptedEstimators), std::end(kAcceptedEstimators), a.estimator) ==
      std::end(kAcceptedEstimators)) {
    std::string names;
    for (const char* n : kAcceptedEstimators) names += (names.empty() ? "" : "|") + std::string(n);
    throw ls::SpecError("estimator", "'" + a.estimator + "' is not one of " + names);
  }
  const ls::EstimatorKind kind = ls::parse_estimator_kind(a.estimator);
  const bool whole_vector = kind == ls::EstimatorKind::inclination;
  lc::ImuCsvOptions csv;
  csv.min_samples = 3;
  const lc::ImuRecording rec = lc::read_imu_csv(a.imu, csv);

  const ls::EstimatorSpec spec = estimator_spec(a);
  ls::Estimators on_x = ls::make_estimators(spec);  // tilt of the IMU's x axis: pitch
  ls::Estimators on_y = ls::make_estimators(spec);  // tilt of its y axis (turned sample)
  // read_imu_csv accepts only regular stamps: no dropouts; the rule is set wide of the period.
  const lt::ImuSampleTimingConfig<double> timing = ls::imu_timing_config(10.0 * rec.period,
                                                                         rec.period);
  lt::ImuSampleTiming<double> timing_x(timing);
  lt::ImuSampleTiming<double> timing_y(timing);

  std::string csv_text = "t,roll,pitch,status_x,status_y\n";
  csv_text.reserve(csv_text.size() + rec.samples.size() * 64);
  std::map<std::string, std::size_t> status_counts;
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    if ((k & 0xFFFF) == 0) lt::apps::throw_if_interrupted();
    const double t = rec.time[k];
    on_x.update(rec.samples[k], timing_x.next(t));
    if (!whole_vector) on_y.update(lt::apps::turned_to_y_axis(rec.samples[k]), timing_y.next(t));
    const lt::PitchEstimate<double>& ex = *on_x.selected(kind);
    const lt::PitchEstimate<double>& ey = whole_vector ? ex : *on_y.selected(kind);
    const lt::apps::RollPitch rp =
        whole_vector ? lt::apps::RollPitch{ex.roll, ex.pitch}
                     : lt::apps::roll_pitch_from_axis_tilts(ex.pitch, ey.pitch);
    if (!std::isfinite(rp.roll) || !std::isfinite(rp.pitch))
      throw std::runtime_error(a.imu + ": sample " + std::to_string(k + 1) +
                               ": the estimate is not finite (nothing written)");
    ++status_counts[std::string("x:") + lt::to_string(ex.status)];
    ++status_counts[std::string("y:") + lt::to_string(ey.status)];
    csv_text += format_row(t, rp, ex.status, ey.status);
  }

  nlohmann::ordered_json j;
  j["tool"] = "lpv_estimate";
  j["imu"] = a.imu;
  j["estimator"] = ls::to_string(kind);
  j["method"] = whole_vector ? "roll and pitch from the whole specific force and rate, no odometry"
                             : "pitch-only estimator on the IMU's x axis and on its y axis";
  j["kalman_q"] = spec.kalman.q;
  j["kalman_r"] = spec.kalman.r;
  j["samples"] = rec.samples.size();
  j["sample_period"] = rec.period;
  j["duration_s"] = rec.time.back() - rec.time.front();
  j["status_counts"] = status_counts;

  lt::apps::OutputSet out(a.out, {"estimate.csv", "estimate.json"});
  out.write("estimate.csv", csv_text);
  out.write("estimate.json", j.dump(2) + "\n");
  lt::apps::throw_if_interrupted();
  out.publish();
  if (!a.quiet)
    std::printf("lpv_estimate: %s over %zu samples of %s -> %s\n", ls::to_string(kind),
                rec.samples.size(), a.imu.c_str(), a.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{
      "lpv_estimate: runs an estimator of the wiring layer (kf, accel, gyro, inclination) over an "
      "imu.csv "
      "(t,ax,ay,az,gx,gy,gz, FLU specific force and rate) and writes its roll and pitch per "
      "sample to DIR/estimate.csv and a summary to DIR/estimate.json."};
  app.add_option("--imu", a.imu, "imu.csv (docs/outputs.md)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--estimator", a.estimator,
                 "kf, accel, gyro or inclination (lpv_sim's names; inclination without odometry)")
      ->capture_default_str();
  app.add_option("--out", a.out, "Output directory (replaced as a set)")->required();
  app.add_option("--kalman-q", a.kalman_q, "q of the Kalman filter (eq. 25; default 0.01)")
      ->check(lt::apps::finite_in(lt::apps::kKalmanQ.lo, lt::apps::kKalmanQ.hi));
  app.add_option("--kalman-r", a.kalman_r, "R of the Kalman filter [rad^2] (default 4e-4)")
      ->check(lt::apps::finite_in(lt::apps::kKalmanR.lo, lt::apps::kKalmanR.hi));
  app.add_flag("-q,--quiet", a.quiet, "No summary on stdout");
  CLI11_PARSE(app, argc, argv);
  lt::apps::install_interrupt_handlers();
  try {
    return run(a);
  } catch (const lt::apps::Interrupted& e) {
    std::fprintf(stderr, "lpv_estimate: %s (nothing written)\n", e.what());
    return e.exit_code();
  } catch (const ls::SpecError& e) {
    std::fprintf(stderr, "lpv_estimate: error: --%s: %s\n", e.option().c_str(), e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lpv_estimate: error: %s\n", e.what());
    return 1;
  }
}
