// lpv_sim: one closed-loop run of a scenario on the ODE plant.
//   lpv_sim --scenario FILE --controller lpv|nonlinear|linear --out DIR [options]
// Writes DIR/trace.csv, DIR/imu.csv (streamed while it runs; not with --no-trace) and
// DIR/metrics.json as one set (output_set.hpp, docs/outputs.md). With --batch-seeds S...
// --no-trace it runs the scenario once per seed in this process (a campaign's runs without a
// process and a file set each) and writes DIR/batch.json, every run's metrics.json object or
// its error.
// Exit codes: 0 written (a batch: every run ok); 1 an error (a batch: batch.json is written
// when only some runs failed); 130/143 SIGINT/SIGTERM (nothing written); CLI11's >= 100 for a
// bad command line.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "lpv_tracker/io/calibration_file.hpp"
#include "lpv_tracker/io/file_limits.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "lpv_tracker/sim/metrics.hpp"
#include "lpv_tracker/sim/run_phases.hpp"
#include "lpv_tracker/sim/wiring.hpp"
#include "metrics_json.hpp"
#include "output_set.hpp"
#include "trace_writer.hpp"

namespace lt = lpv_tracker;
namespace fs = std::filesystem;

namespace {

struct Args {
  std::string scenario;
  std::string controller = "lpv";
  std::string out;
  std::string gains;
  std::string polytope_gains = lpv_tracker::sim::default_polytope_gain_file();
  std::string estimator = "kf";
  std::string tilt_mode = "feedforward";
  bool no_tilt_compensation = false;
  bool body_rate = false;
  bool wheel_slope = false;
  bool inclination_no_odometry = false;
  std::string governor;                    ///< "", "on", "off": the scenario's governor.enabled
  std::optional<double> governor_friction;  ///< overrides the scenario's governor.friction
  std::string pose_source = "truth";
  std::string friction_normal;  ///< "" (the scenario's physics.friction_normal) or a name of it
  std::optional<int> friction_iterations;  ///< overrides physics.friction_iterations
  std::optional<std::uint64_t> seed;
  std::vector<std::uint64_t> batch_seeds;  ///< --batch-seeds: one run per seed, batch.json
  std::optional<double> duration;
  std::optional<double> physics_dt;  ///< overrides the scenario's rates.physics_dt [s]
  std::optional<double> kalman_q;
  double innovation_gate = 0.0;
  std::optional<double> kalman_r;
  std::string calibration;
  double max_tilt_deg = 60.0;
  double model_wheel_radius = 0.0;  ///< 0: the scenario robot's
  double model_track = 0.0;         ///< 0: the scenario robot's
  bool allow_unverified = false;
  bool quiet = false;
  bool no_trace = false;
};

/// Progress bar on a terminal; nothing when stderr is not one.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && ::isatty(STDERR_FILENO)) {}
  void update(double t, double total) {
    if (!enabled_) return;
    const int pct = total > 0 ? int(100.0 * t / total) : 100;
    if (pct == last_) return;
    last_ = pct;
    const int filled = pct * 30 / 100;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%%  t = %6.2f s", filled,
                 "==============================", 30 - filled, "", pct, t);
    std::fflush(stderr);
  }
  ~Progress() {
    if (enabled_ && last_ >= 0) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  int last_ = -1;
};

/// The scenario with the command line's overrides; --duration is checked against the work
/// bounds (io/file_limits.hpp) like the file's duration.
lt::io::Scenario load_scenario(const Args& a) {
  lt::io::Scenario scenario = lt::io::load_scenario_file(a.scenario);
  if (a.seed) scenario.seed = *a.seed;
  if (a.duration) {
    const std::string why = lt::io::run_length_problem(*a.duration, scenario.physics_dt,
                                                       scenario.control_dt, scenario.imu.rate_hz);
    if (!why.empty()) throw std::invalid_argument("--duration: " + why);
    scenario.duration = *a.duration;
  }
  if (a.physics_dt) {
    const std::string why = lt::io::physics_dt_problem(*a.physics_dt, scenario.control_dt,
                                                       scenario.imu.rate_hz, scenario.duration);
    if (!why.empty()) throw std::invalid_argument("--physics-dt: " + why);
    scenario.physics_dt = *a.physics_dt;
  }
  if (!a.governor.empty()) scenario.governor_enabled = a.governor == "on";
  if (a.governor_friction) scenario.governor.friction = *a.governor_friction;
  if (!a.friction_normal.empty())  // CLI11 checked the name
    (void)lt::sim::parse_friction_normal(a.friction_normal, scenario.friction_normal);
  if (a.friction_iterations) scenario.friction_iterations = *a.friction_iterations;
  return scenario;
}

/// Names parsed once, files loaded, R set: the wiring layer (lpv_tracker/sim/wiring.hpp).
lt::sim::ClosedLoopOptions make_options(const Args& a, const lt::io::Scenario& scenario,
                                        lt::sim::ControllerSpec& spec) {
  lt::sim::ControllerChoice choice;
  choice.kind = lt::sim::parse_controller_kind(a.controller);
  choice.gains = a.gains;
  choice.polytope_gains = a.polytope_gains;
  choice.allow_unverified_gains = a.allow_unverified;
  choice.tilt.mode = a.no_tilt_compensation ? lt::TiltCompensationMode::off
                                            : lt::sim::parse_tilt_mode(a.tilt_mode);
  choice.tilt.max_tilt = a.max_tilt_deg * M_PI / 180.0;
  choice.tilt.body_rate = a.body_rate;
  spec = lt::sim::load_controller_spec(choice);
  lt::sim::ClosedLoopOptions opt;
  opt.set_controller(spec);
  opt.estimator = lt::sim::parse_estimator_kind(a.estimator);
  opt.pose_source = lt::sim::parse_pose_source(a.pose_source);

  opt.kalman.r = lt::sim::kalman_r_from_accel_noise(scenario.imu.accel_noise_std);  // eq. (25)
  opt.inclination.accel_noise_std = scenario.imu.accel_noise_std;
  opt.inclination_odometry = !a.inclination_no_odometry;
  // lpv_calibrate's q, R and initial bias; explicit --kalman-q / --kalman-r still win.
  if (!a.calibration.empty()) {
    const lt::io::CalibrationFile cal = lt::io::load_calibration_file(a.calibration);
    opt.kalman = cal.apply_to(opt.kalman);
    if (cal.mounting) opt.imu_correction = cal.mounting->correction();  // mounting, gyro bias
  }
  if (a.kalman_r) opt.kalman.r = *a.kalman_r;
  if (a.kalman_q) opt.kalman.q = *a.kalman_q;
  if (a.innovation_gate > 0) opt.kalman.innovation_gate = a.innovation_gate;
  opt.model_wheel_radius = a.model_wheel_radius;
  opt.model_track = a.model_track;
  opt.governor = scenario.governor_enabled;
  opt.wheel_slope = a.wheel_slope;
  return opt;
}

/// The plan: v_r0 / cos(slope) along the simulated part of the reference path, against the
/// polytope (docs/design.md section 5).
void warn_about_the_plan(const Args& a, const lt::io::Scenario& scenario,
                         const lt::sim::ClosedLoopOptions& opt) {
  // The speeds only: no lateral edge search (search_width 0), which would cost more.
  const lt::io::PathTerrainReport plan = lt::io::analyse_path_on_terrain(scenario, 0.02, 0.0);
  if (plan.min_compensated_speed < opt.polytope_min ||
      plan.max_compensated_speed > opt.polytope_max)
    std::fprintf(stderr,
                 "lpv_sim: warning: %s: the planned compensated speed v_r0 / cos(slope) spans "
                 "[%.3f, %.3f] m/s, outside the polytope [%g, %g] m/s\n",
                 a.scenario.c_str(), plan.min_compensated_speed, plan.max_compensated_speed,
                 opt.polytope_min, opt.polytope_max);
}

/// What one closed-loop run leaves besides its files: its metrics (computed as the rows stream,
/// so memory does not grow with the run) and the loop's counters.
struct RunRecord {
  lt::sim::Metrics metrics;
  double wall_time_s = 0.0;
  std::uint64_t imu_gaps = 0;
  std::uint64_t physics_steps = 0;
  std::uint64_t friction_resolves = 0;
};

/// Runs the loop to its end, streaming trace.csv and imu.csv into the output set's staging
/// directory through bounded buffers (none with --no-trace); SIGINT/SIGTERM stop it between
/// control steps (Interrupted).
RunRecord simulate(const lt::io::Scenario& scenario, const lt::sim::ClosedLoopOptions& opt,
                   const lt::sim::MetricsOptions& mopt, const Args& a, lt::apps::OutputSet& out) {
  lt::sim::ClosedLoop loop(scenario, opt);
  lt::sim::MetricsAccumulator metrics(mopt);
  RunRecord rec;
  std::optional<lt::apps::TraceWriter> trace;
  if (!a.no_trace) trace.emplace(out);
  Progress progress(!a.quiet);
  std::chrono::steady_clock::duration in_steps{0};  // the loop's own time, not the writing
  while (!loop.finished()) {
    lt::apps::throw_if_interrupted();
    const auto t0 = std::chrono::steady_clock::now();
    const lt::sim::TraceRow& row = loop.step();
    in_steps += std::chrono::steady_clock::now() - t0;
    metrics.add(row);
    if (trace) trace->add(row, loop.last_imu_samples());
    progress.update(loop.time(), loop.duration());
  }
  rec.wall_time_s = std::chrono::duration<double>(in_steps).count();
  rec.imu_gaps = loop.imu_gaps();
  rec.physics_steps = loop.plant().physics_steps();
  rec.friction_resolves = loop.plant().friction_resolves();
  if (trace) trace->close();
  rec.metrics = metrics.finish();
  return rec;
}

/// The phase options of docs/outputs.md "Phases" at the scenario's control period.
lt::sim::PhaseOptions phase_options(const lt::io::Scenario& scenario) {
  lt::sim::PhaseOptions o;
  o.time_step = scenario.control_dt;
  return o;
}

/// metrics.json's phase keys (docs/outputs.md "Phases"): the span the whole-run metrics cover,
/// the stop's settling, the phase boundaries and each phase's metrics (null: no rows).
void phases_json(nlohmann::ordered_json& j, lt::apps::MetricsJson& mj, const lt::sim::Metrics& m,
                 const lt::sim::PhaseSchedule& ps) {
  mj.set("reference_end", ps.reference_end);
  mj.set("metric_span_s", m.metric_span_s);
  mj.set("stop_overshoot", m.stop_overshoot);
  mj.set("stop_settling_time", m.stop_settling_time);
  mj.set("stop_final_error", m.stop_final_error);
  const lt::sim::PhaseOptions po;
  j["phase_options"] = {{"startup_settle", po.startup_settle},
                        {"stop_settle", po.stop_settle},
                        {"push_settle", po.push_settle},
                        {"crease_distance", po.crease_distance},
                        {"slope_threshold", po.slope_threshold},
                        {"crease_min_change", po.crease_min_change}};
  j["crease_arc_lengths"] = ps.crease_arc_lengths;
  nlohmann::ordered_json iv = nlohmann::ordered_json::array();
  for (const lt::sim::PhaseInterval& i : ps.intervals)
    iv.push_back({i.t0, i.t1, lt::sim::to_string(i.phase)});
  j["phase_intervals"] = iv;
  nlohmann::ordered_json phases = nlohmann::ordered_json::object();
  for (lt::sim::RunPhase p : lt::sim::all_run_phases()) {
    const std::string name = lt::sim::to_string(p);
    const std::optional<lt::sim::PhaseMetrics>& pm = m.phases[std::size_t(p)];
    if (!pm) {
      phases[name] = nullptr;
      continue;
    }
    nlohmann::ordered_json o;
    const std::string path = "phases." + name;
    mj.set_in(o, path, "duration_s", pm->duration_s);
    mj.set_in(o, path, "rms_e1", pm->rms_e1);
    mj.set_in(o, path, "rms_e2", pm->rms_e2);
    mj.set_in(o, path, "rms_e3", pm->rms_e3);
    mj.set_in(o, path, "max_abs_e1", pm->max_abs_e1);
    mj.set_in(o, path, "max_abs_e2", pm->max_abs_e2);
    mj.set_in(o, path, "max_abs_e3", pm->max_abs_e3);
    mj.set_in(o, path, "ground_speed_rms_error", pm->ground_speed_rms_error);
    mj.set_in(o, path, "pitch_rmse", pm->pitch_rmse);
    mj.set_in(o, path, "pitch_rmse_kf", pm->pitch_rmse_kf);
    mj.set_in(o, path, "pitch_rmse_accel", pm->pitch_rmse_accel);
    mj.set_in(o, path, "pitch_rmse_gyro", pm->pitch_rmse_gyro);
    mj.set_in(o, path, "max_abs_pitch_error_kf", pm->max_abs_pitch_error_kf);
    mj.set_in(o, path, "pitch_rmse_incl", pm->pitch_rmse_incl);
    mj.set_in(o, path, "time_outside_polytope", pm->time_outside_polytope);
    phases[name] = o;
  }
  j["phases"] = phases;
}

/// metrics.json's object (docs/outputs.md): the run's settings, then its metrics, non-finite ones
/// as "nan"/"inf"/"-inf" and listed in non_finite_metrics.
nlohmann::ordered_json metrics_object(const Args& a, const lt::io::Scenario& scenario,
                                      const lt::sim::ClosedLoopOptions& opt,
                                      const lt::sim::ControllerSpec& spec,
                                      const lt::sim::Metrics& m, const RunRecord& rec,
                                      const lt::sim::PhaseSchedule& phases) {
  nlohmann::ordered_json j;
  j["scenario"] = scenario.name;
  j["scenario_file"] = a.scenario;
  j["controller"] = lt::sim::to_string(opt.controller);
  j["gains"] = spec.gains_file.empty() ? nlohmann::ordered_json(nullptr)
                                       : nlohmann::ordered_json(spec.gains_file);
  j["estimator"] = lt::sim::to_string(opt.estimator);
  j["tilt_compensation"] = opt.tilt_mode != lt::TiltCompensationMode::off;
  j["tilt_mode"] = lt::sim::to_string(opt.tilt_mode);
  j["body_rate"] = opt.body_rate;
  j["wheel_slope"] = opt.wheel_slope;
  j["governor"] = opt.governor;
  if (opt.governor) j["governor_friction"] = scenario.governor.friction;
  j["pose_source"] = lt::sim::to_string(opt.pose_source);
  j["seed"] = scenario.seed;
  j["control_dt"] = scenario.control_dt;
  j["physics_dt"] = scenario.physics_dt;
  j["polytope"] = {opt.polytope_min, opt.polytope_max};
  j["kalman_q"] = opt.kalman.q;
  j["innovation_gate"] = opt.kalman.innovation_gate;
  j["kalman_r"] = opt.kalman.r;
  lt::apps::MetricsJson mj(j);
  mj.set("duration_s", m.duration_s);
  mj.set("rms_e1", m.rms_e1);
  mj.set("rms_e2", m.rms_e2);
  mj.set("rms_e3", m.rms_e3);
  mj.set("max_abs_e2", m.max_abs_e2);
  mj.set("ground_speed_rms_error", m.ground_speed_rms_error);
  mj.set("pitch_rmse", m.pitch_rmse);
  mj.set("pitch_rmse_kf", m.pitch_rmse_kf);
  mj.set("pitch_rmse_accel", m.pitch_rmse_accel);
  mj.set("pitch_rmse_gyro", m.pitch_rmse_gyro);
  mj.set("time_outside_polytope", m.time_outside_polytope);
  mj.set("recovery_time", m.recovery_time);
  j["imu_faults"] = scenario.imu.faults.size();
  j["imu_gaps"] = rec.imu_gaps;
  mj.set("max_abs_pitch_error_kf", m.max_abs_pitch_error_kf);
  mj.set("pitch_reconvergence_time", m.pitch_reconvergence_time);
  mj.set("wall_time_s", rec.wall_time_s);
  const double wall = rec.wall_time_s;
  mj.set("real_time_factor", wall > 0 ? std::optional<double>(m.duration_s / wall) : std::nullopt);
  j["physics_steps"] = rec.physics_steps;
  // Appended after the keys of earlier versions (their names and order are kept).
  j["inclination_odometry"] = opt.inclination_odometry;
  mj.set("pitch_rmse_incl", m.pitch_rmse_incl);
  mj.set("max_abs_pitch_error_incl", m.max_abs_pitch_error_incl);
  mj.set("roll_rmse_incl", m.roll_rmse_incl);
  mj.set("incl_slip_time", m.incl_slip_time);
  phases_json(j, mj, m, phases);
  j["friction_normal"] = lt::sim::to_string(scenario.friction_normal);
  j["friction_iterations"] = scenario.friction_iterations;
  j["friction_resolves"] = rec.friction_resolves;
  mj.finish();
  return j;
}

/// The metrics options of a run of `scenario`: control period, IMU-fault event, phases.
lt::sim::MetricsOptions metrics_options(const lt::io::Scenario& scenario) {
  lt::sim::MetricsOptions mopt;
  mopt.control_dt = scenario.control_dt;
  if (!scenario.imu.faults.empty()) {  // pitch re-convergence after the first IMU fault ends
    double first_end = INFINITY;
    for (const auto& f : scenario.imu.faults) first_end = std::min(first_end, f.end());
    mopt.pitch_event_time = first_end;
  }
  mopt.phases = lt::sim::run_phases(scenario, phase_options(scenario));
  return mopt;
}

void warn_if_outside_polytope(const Args& a, const lt::sim::ClosedLoopOptions& opt,
                              const lt::sim::Metrics& m) {
  if (m.time_outside_polytope > 0)
    std::fprintf(stderr,
                 "lpv_sim: warning: %s: the compensated speed v_r left the polytope [%g, %g] m/s "
                 "for %.2f s\n",
                 a.scenario.c_str(), opt.polytope_min, opt.polytope_max, m.time_outside_polytope);
}

void print_summary(const Args& a, const lt::io::Scenario& scenario, const RunRecord& rec) {
  const lt::sim::Metrics& m = rec.metrics;
  std::printf(
      "%s %s: rms e1 %.4f m, e2 %.4f m, e3 %.4f rad, pitch rmse %.4f rad, %.0fx real time\n",
      scenario.name.c_str(), a.controller.c_str(), m.rms_e1, m.rms_e2, m.rms_e3, m.pitch_rmse,
      rec.wall_time_s > 0 ? m.duration_s / rec.wall_time_s : 0.0);
}

int run(const Args& a) {
  lt::io::Scenario scenario = load_scenario(a);
  lt::sim::ControllerSpec spec;
  const lt::sim::ClosedLoopOptions opt = make_options(a, scenario, spec);
  warn_about_the_plan(a, scenario, opt);

  // Staged beside --out and published as one set (output_set.hpp); checked before the run.
  // --no-trace: the set is metrics.json alone (an earlier set's trace and IMU files go).
  const std::vector<std::string> files = {"trace.csv", "imu.csv", "metrics.json"};
  lt::apps::OutputSet out(
      a.out, a.no_trace ? std::vector<std::string>{"metrics.json"} : files,
      a.no_trace ? std::vector<std::string>{"trace.csv", "imu.csv", "metrics.json", "batch.json"}
                 : std::vector<std::string>{"batch.json"});
  const lt::sim::MetricsOptions mopt = metrics_options(scenario);
  const RunRecord rec = simulate(scenario, opt, mopt, a, out);
  // A scenario name that is not UTF-8 fails in dump(), before anything is written.
  const std::string metrics =
      metrics_object(a, scenario, opt, spec, rec.metrics, rec, *mopt.phases).dump(2) + "\n";

  lt::apps::throw_if_interrupted();
  out.write("metrics.json", metrics);
  lt::apps::throw_if_interrupted();
  out.publish();

  warn_if_outside_polytope(a, opt, rec.metrics);
  if (!a.quiet) print_summary(a, scenario, rec);
  return 0;
}

/// --batch-seeds: the scenario once per seed, in order, in this process (files, gains and the
/// plan read once); DIR/batch.json holds {"scenario_file", "runs": [{"seed", "status": "ok",
/// "metrics": <metrics.json's object>} or {"seed", "status": "failed", "error"}]}. A failed run
/// does not stop the others; an interrupt stops the batch with nothing written.
int run_batch(const Args& a) {
  lt::io::Scenario scenario = load_scenario(a);
  lt::sim::ControllerSpec spec;
  const lt::sim::ClosedLoopOptions opt = make_options(a, scenario, spec);
  warn_about_the_plan(a, scenario, opt);
  lt::apps::OutputSet out(a.out, {"batch.json"}, {"trace.csv", "imu.csv", "metrics.json"});
  const lt::sim::MetricsOptions mopt = metrics_options(scenario);

  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  int failed = 0;
  for (const std::uint64_t seed : a.batch_seeds) {
    scenario.seed = seed;
    nlohmann::ordered_json entry;
    entry["seed"] = seed;
    try {
      const RunRecord rec = simulate(scenario, opt, mopt, a, out);
      nlohmann::ordered_json m = metrics_object(a, scenario, opt, spec, rec.metrics, rec,
                                                *mopt.phases);
      (void)m.dump();  // not UTF-8: fails here, as this run's error
      entry["status"] = "ok";
      entry["metrics"] = std::move(m);
      warn_if_outside_polytope(a, opt, rec.metrics);
      if (!a.quiet) print_summary(a, scenario, rec);
    } catch (const lt::apps::Interrupted&) {
      throw;
    } catch (const std::exception& e) {
      ++failed;
      entry["status"] = "failed";
      entry["error"] = e.what();
      std::fprintf(stderr, "lpv_sim: error: %s: seed %llu: %s\n", a.scenario.c_str(),
                   static_cast<unsigned long long>(seed), e.what());
    }
    runs.push_back(std::move(entry));
  }
  nlohmann::ordered_json batch;
  batch["scenario_file"] = a.scenario;
  batch["runs"] = std::move(runs);
  lt::apps::throw_if_interrupted();
  out.write("batch.json", batch.dump(1) + "\n");
  lt::apps::throw_if_interrupted();
  out.publish();
  return failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{
      "lpv_sim: runs one scenario in closed loop on the ODE plant and writes trace.csv, imu.csv "
      "and metrics.json (docs/outputs.md)."};
  app.add_option("--scenario", a.scenario, "Scenario YAML file (config/scenarios/)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--controller", a.controller, "Tracking controller")
      ->check(CLI::IsMember({"lpv", "nonlinear", "linear"}))
      ->capture_default_str();
  app.add_option("--out", a.out,
                 "Output directory (created if missing), replaced as a whole by the new set: it "
                 "may hold only trace.csv, imu.csv, metrics.json and batch.json")
      ->required();
  app.add_option("--gains", a.gains,
                 "Gain YAML file (default: config/gains/paper.yaml for lpv, "
                 "config/gains/linear.yaml for linear; unused by nonlinear)")
      ->check(CLI::ExistingFile);
  app.add_option("--polytope-gains", a.polytope_gains,
                 "Gain file whose [p_min, p_max] defines the polytope for the non-LPV "
                 "controllers' outside_polytope flag")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--estimator", a.estimator,
                 "Pitch fed to the controller: kf (Kalman, eqs. 23-25), accel (eq. 21), gyro "
                 "(eq. 22), inclination (odometry-aided roll/pitch filter) or truth")
      ->check(CLI::IsMember({"kf", "accel", "gyro", "truth", "inclination"}))
      ->capture_default_str();
  app.add_flag("--no-tilt-compensation", a.no_tilt_compensation,
               "Use v_r = v_r0 instead of eq. (11)");
  app.add_flag("--inclination-no-odometry", a.inclination_no_odometry,
               "Run the inclination filter without the wheel odometry (the plain roll/pitch "
               "filter)");
  app.add_option("--tilt-mode", a.tilt_mode,
                 "feedforward: eq. (11) in the feedforward (the paper); whole: the whole linear "
                 "command divided by cos(theta_hat)")
      ->check(CLI::IsMember({"feedforward", "whole"}))
      ->capture_default_str();
  app.add_flag("--body-rate", a.body_rate,
               "Send the body z rate omega_z = psi' cos(theta_hat) / cos(phi_hat) instead of the "
               "yaw rate psi' (the paper's psi' = omega, default)");
  app.add_flag("--wheel-slope", a.wheel_slope,
               "Compensate (eq. 11) with the slope under the driven wheels: theta_hat recorded "
               "half the wheel-caster distance back along the wheel odometry (default: theta_hat, "
               "the chassis pitch)");
  app.add_option("--governor", a.governor,
                 "Slope speed governor (time-scales the reference from the estimated slope, the "
                 "wheel torque limit and the friction): on or off; default the scenario's "
                 "governor.enabled (off without one)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--governor-friction", a.governor_friction,
                 "The governor's friction coefficient (default the scenario's governor.friction, "
                 "else min(wheels.friction, terrain.ground_friction))")
      ->check(lt::apps::finite_in(0.01, 10.0));
  app.add_option("--max-tilt-deg", a.max_tilt_deg, "Clamp of |theta_hat| in eq. (11) [deg]")
      ->check(lt::apps::finite_in(0.1, 89.9))
      ->capture_default_str();
  app.add_option("--model-wheel-radius", a.model_wheel_radius,
                 "Wheel radius the controller side assumes (command to wheel speeds, odometry) "
                 "[m]; default: the scenario robot's (a physics campaign perturbs that one)")
      ->check(lt::apps::finite_in(0.001, 10.0));
  app.add_option("--model-track", a.model_track,
                 "Wheel track the controller side assumes [m]; default: the scenario robot's")
      ->check(lt::apps::finite_in(0.001, 10.0));
  app.add_option("--pose-source", a.pose_source,
                 "Pose the controller sees: truth, odometry (wheel odometry), odometry-tilt "
                 "(wheel odometry with ground distance = wheel distance x cos(theta_hat))")
      ->check(CLI::IsMember({"truth", "odometry", "odometry-tilt"}))
      ->capture_default_str();
  app.add_option("--friction-normal", a.friction_normal,
                 "The normal force N of each contact's friction bound mu N: previous_step "
                 "(the contact's force in the previous step's solution), lcp (ODE's "
                 "dContactApprox1) or contact_law (the contact's spring-damper law at the "
                 "start of the step); docs/experiments.md; default the scenario's "
                 "physics.friction_normal (previous_step without one)")
      ->check(CLI::IsMember({"lcp", "contact_law", "previous_step"}));
  app.add_option("--friction-iterations", a.friction_iterations,
                 "previous_step: solve a step again, with the normal forces it solved as the "
                 "friction bounds, while one differs from its bound by more than 5 %, up to N "
                 "times (0: never); docs/experiments.md; default the scenario's "
                 "physics.friction_iterations (0 without one)")
      ->check(CLI::Range(0, lt::sim::PlantConfig::kMaxFrictionIterations));
  CLI::Option* seed_opt =
      app.add_option("--seed", a.seed, "Override the scenario's seed (IMU noise, ODE)");
  app.add_option("--duration", a.duration,
                 "Override the scenario's duration [s] (the scenario files' bounds apply, "
                 "docs/outputs.md; at least one control period)")
      ->check(lt::apps::finite_in(lt::io::limits::kDuration.lo, lt::io::limits::kDuration.hi));
  app.add_option("--physics-dt", a.physics_dt,
                 "Override the scenario's rates.physics_dt, the ODE step [s] (for convergence "
                 "studies and campaigns; docs/experiments.md): rates.control_dt and the IMU "
                 "period must stay whole multiples of it")
      ->check(lt::apps::finite_in(lt::io::limits::kPhysicsDt.lo, lt::io::limits::kPhysicsDt.hi));
  app.add_option("--innovation-gate", a.innovation_gate,
                 "Kalman innovation gate on nu^2 / S (e.g. 9 = 3 sigma; 0 = off, the paper): "
                 "accelerometer samples outside it are not fused")
      ->check(lt::apps::finite_in(0.0, lt::apps::kMaxInnovationGate))
      ->capture_default_str();
  app.add_option("--kalman-q", a.kalman_q,
                 "Kalman process-noise scale q of eq. (25) (default 0.01)")
      ->check(lt::apps::finite_in(lt::apps::kKalmanQ.lo, lt::apps::kKalmanQ.hi));
  app.add_option("--kalman-r", a.kalman_r,
                 "Kalman measurement variance R of eq. (25) [rad^2] (default: "
                 "(accel_noise_std / g)^2 of the scenario's IMU)")
      ->check(lt::apps::finite_in(lt::apps::kKalmanR.lo, lt::apps::kKalmanR.hi));
  app.add_option("--calibration", a.calibration,
                 "Calibration YAML from lpv_calibrate: its kalman block sets the Kalman q, R and "
                 "initial gyro bias (--kalman-q/--kalman-r override it), its mounting block "
                 "rotates every IMU sample into the body's axes and removes the gyro bias")
      ->check(CLI::ExistingFile);
  app.add_flag("--allow-unverified-gains", a.allow_unverified,
               "Accept a gain that fails its D-region re-verification at load");
  CLI::Option* no_trace_opt =
      app.add_flag("--no-trace", a.no_trace,
                   "Write metrics.json only (no trace.csv, no imu.csv): for campaigns that need "
                   "the metrics alone");
  app.add_option("--batch-seeds", a.batch_seeds,
                 "Run the scenario once per seed given, in this process, and write DIR/batch.json "
                 "(every run's metrics.json object, or its error) instead of metrics.json: a "
                 "campaign's runs without a process each (needs --no-trace; at most 1000 distinct "
                 "seeds)")
      ->expected(1, 1000)
      ->excludes(seed_opt)
      ->needs(no_trace_opt);
  app.add_flag("-q,--quiet", a.quiet, "No progress bar and no summary line");
  CLI11_PARSE(app, argc, argv);
  std::vector<std::uint64_t> sorted = a.batch_seeds;
  std::sort(sorted.begin(), sorted.end());
  const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
  if (twice != sorted.end())
    return app.exit(CLI::ValidationError("--batch-seeds", std::to_string(*twice) + " given twice"));
  lt::apps::install_interrupt_handlers();
  try {
    return a.batch_seeds.empty() ? run(a) : run_batch(a);
  } catch (const lt::apps::Interrupted& e) {
    std::fprintf(stderr, "\nlpv_sim: %s: nothing written, %s unchanged\n", e.what(),
                 a.out.c_str());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nlpv_sim: error: %s\n", e.what());
    return 1;
  }
}
