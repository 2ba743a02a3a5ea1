// Fault injection: the IMU model's faults in isolation, the scenario `faults` list,
// and the six fault scenarios of config/scenarios/faults/ in closed loop, each against the
// expectation stated in its file. Every tolerance is named with its unit; the measured values
// are printed (RecordProperty / stdout) for the report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/metrics.hpp"
#include "sim_test_support.hpp"
#include "text_file.hpp"
#include "shipped_config.hpp"

namespace lt = lpv_tracker;
using lt::sim::test::shipped_gains;
using lt::sim::test::shipped_scenario;
using lt::sim::ClosedLoop;
using lt::sim::ClosedLoopOptions;
using lt::sim::ControllerKind;
using lt::sim::ImuFault;
using lt::sim::ImuModel;
using lt::sim::ImuParams;
using lt::sim::TraceRow;

namespace {

const std::string kConfig = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/";
const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// ---- IMU model in isolation -------------------------------------------------------------------

ImuParams noisy() {
  ImuParams p;
  p.rate_hz = 100.0;
  p.position.setZero();
  p.accel_noise_std = 0.1;
  p.gyro_noise_std = 0.01;
  p.gyro_bias = {0.0, 0.02, 0.0};
  return p;
}

/// All samples of `seconds` of a stationary level body (physics at 1 kHz).
std::vector<lt::sim::StampedImuSample> still_samples(ImuModel& imu, double seconds) {
  std::vector<lt::sim::StampedImuSample> out;
  lt::sim::PlantState a, b;
  const double dt = 0.001;
  const int steps = int(std::lround(seconds / dt));
  for (int k = 0; k < steps; ++k) {
    a.time = k * dt;
    b.time = (k + 1) * dt;
    imu.on_physics_step(a, b, dt);
    while (imu.has_sample()) out.push_back(imu.pop());
  }
  return out;
}

ImuFault fault(ImuFault::Kind kind, double start, double duration = 0.0,
               Eigen::Vector3d v = Eigen::Vector3d::Zero(), double rate_hz = 0.0) {
  ImuFault f;
  f.kind = kind;
  f.start = start;
  f.duration = duration;
  f.vector = v;
  f.rate_hz = rate_hz;
  return f;
}

TEST(ImuFaults, DropoutWithholdsExactlyTheSamplesInItsWindowAndKeepsTheNoiseSequence) {
  ImuParams p = noisy();
  ImuModel clean(p, kGravity, 7);
  p.faults.push_back(fault(ImuFault::Kind::dropout, 0.3, 0.2));
  ImuModel faulty(p, kGravity, 7);
  const auto a = still_samples(clean, 1.0);
  const auto b = still_samples(faulty, 1.0);
  ASSERT_EQ(a.size(), 100u);
  ASSERT_EQ(b.size(), 80u);  // samples at t = 0.30 .. 0.49 s are missing
  EXPECT_EQ(faulty.samples_withheld(), 20u);
  std::size_t j = 0;
  for (const auto& s : a) {
    if (s.time >= 0.3 - 1e-9 && s.time < 0.5 - 1e-9) continue;
    ASSERT_LT(j, b.size());
    EXPECT_DOUBLE_EQ(b[j].time, s.time);
    // Same noise draws: a sample after the gap is the fault-free one.
    EXPECT_EQ(b[j].measured.specific_force, s.measured.specific_force);
    ++j;
  }
}

TEST(ImuFaults, GyroBiasStepAddsItsVectorFromTheFirstSampleAtItsTime) {
  ImuParams p = noisy();
  p.gyro_noise_std = 0.0;
  const Eigen::Vector3d delta(0.0, 0.1, -0.05);
  p.faults.push_back(fault(ImuFault::Kind::gyro_bias_step, 0.5, 0.0, delta));
  ImuModel imu(p, kGravity, 3);
  for (const auto& s : still_samples(imu, 1.0)) {
    const Eigen::Vector3d expect = s.time < 0.5 - 1e-9 ? p.gyro_bias : p.gyro_bias + delta;
    EXPECT_LT((s.measured.angular_rate - expect).norm(), 1e-12) << "t = " << s.time;
    EXPECT_LT((s.gyro_bias - expect).norm(), 1e-12);
  }
  EXPECT_LT((imu.gyro_bias() - (p.gyro_bias + delta)).norm(), 1e-12);
}

TEST(ImuFaults, OneSpikeHitsOneSampleAndARateGivesAPoissonCount) {
  ImuParams p = noisy();
  p.accel_noise_std = 0.0;
  const Eigen::Vector3d spike(10.0, 0.0, 10.0);  // [m/s^2]
  p.faults.push_back(fault(ImuFault::Kind::accel_spike, 0.25, 0.0, spike));
  p.faults.push_back(fault(ImuFault::Kind::accel_spike, 2.0, 10.0, spike, 10.0));
  ImuModel imu(p, kGravity, 11);
  const Eigen::Vector3d rest(0.0, 0.0, 9.81);
  int early = 0, in_window = 0;
  for (const auto& s : still_samples(imu, 12.0)) {
    const bool hit = (s.measured.specific_force - rest - spike).norm() < 1e-9;
    const bool clean = (s.measured.specific_force - rest).norm() < 1e-9;
    ASSERT_TRUE(hit || clean) << "t = " << s.time;
    if (hit && s.time < 2.0) {
      ++early;
      EXPECT_NEAR(s.time, 0.25, 0.0051);  // the first sample at or after 0.25 s
    }
    if (hit && s.time >= 2.0) {
      EXPECT_LT(s.time, 12.0 + 1e-9);
      ++in_window;
    }
  }
  EXPECT_EQ(early, 1);
  // 10 /s over 10 s: Poisson(100) approximated by Bernoulli(0.1) per sample; 4 sigma ~ +-40.
  EXPECT_NEAR(in_window, 100, 40);
  EXPECT_EQ(imu.spikes_injected(), std::uint64_t(early + in_window));
}

TEST(ImuFaults, ValidationNamesTheFault) {
  ImuParams p = noisy();
  p.faults.push_back(fault(ImuFault::Kind::gyro_bias_step, 1.0));
  p.faults.push_back(fault(ImuFault::Kind::dropout, 1.0, 0.0));  // a dropout needs a duration
  try {
    p.validate();
    FAIL() << "accepted a zero-length dropout";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ImuParams.faults[1].duration"), std::string::npos)
        << e.what();
  }
}

// ---- scenario files ---------------------------------------------------------------------------

lt::io::Scenario fault_scenario(const std::string& name) {
  return shipped_scenario("faults/" + name);
}

TEST(FaultScenarios, AllLoadAreShortAndTheImuOnesCarryTheirFaults) {
  for (const char* n : {"imu_dropout", "gyro_bias_step", "accel_spikes", "low_friction_ramp",
                        "too_steep_ramp", "big_push"}) {
    const auto sc = fault_scenario(n);
    EXPECT_LE(sc.duration, 30.0) << n;  // [s] simulated
  }
  EXPECT_EQ(fault_scenario("imu_dropout").imu.faults.size(), 1u);
  const auto bias = fault_scenario("gyro_bias_step").imu.faults.at(0);
  EXPECT_EQ(bias.kind, ImuFault::Kind::gyro_bias_step);
  EXPECT_DOUBLE_EQ(bias.vector.y(), 0.1);  // delta_y: the FLU pitch axis
  const auto spikes = fault_scenario("accel_spikes").imu.faults;
  ASSERT_EQ(spikes.size(), 2u);
  EXPECT_DOUBLE_EQ(spikes[1].rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(spikes[1].end(), 10.5);
}

TEST(FaultScenarios, AMalformedFaultNamesItsKey) {
  const std::string dir = std::string(LPV_TRACKER_BINARY_DIR) + "/test_faults_tmp";
  std::filesystem::create_directories(dir);
  const std::string src = kConfig + "scenarios/faults/imu_dropout.yaml";
  const auto try_with = [&](const std::string& faults) -> std::string {
    std::string text = lt::test::read_text(src);
    text =
        lt::test::replaced(text.substr(0, text.find("faults:")), "robot: ../../robots/default.yaml",
                           "robot: " + kConfig + "robots/default.yaml");
    const std::string path = dir + "/bad.yaml";
    std::ofstream(path) << text << "faults:\n" << faults;
    try {
      lt::io::load_scenario_file(path);
    } catch (const lt::io::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(try_with("  - {type: imu_dropout, time: 1.0, duration: 2.0}\n"), "");  // the valid one
  EXPECT_NE(try_with("  - {type: imu_dropout, time: 1.0}\n").find("faults[0].duration"),
            std::string::npos);
  EXPECT_NE(try_with("  - {type: gyro_bias_step, time: 1.0}\n").find("faults[0]"),
            std::string::npos);
  EXPECT_NE(try_with("  - {type: accel_spike, time: 1.0, magnitude: [1, 2, 3], rate_hz: 5}\n")
                .find("faults[0].duration"),
            std::string::npos);
  EXPECT_NE(try_with("  - {type: imu_dropout, time: 99.0, duration: 1}\n").find("faults[0].time"),
            std::string::npos);
  EXPECT_NE(try_with("  - {type: brownout, time: 1.0}\n").find("faults[0].type"),
            std::string::npos);
  EXPECT_NE(
      try_with("  - {type: imu_dropout, time: 1.0, duration: .nan}\n").find("faults[0].duration"),
      std::string::npos);
}

// ---- metrics ----------------------------------------------------------------------------------

// compute_metrics' pitch re-convergence on synthetic rows with a known answer.
TEST(FaultMetrics, PitchReconvergenceTimeOnSyntheticRows) {
  std::vector<TraceRow> rows(1000);  // 10 s at 100 Hz
  for (std::size_t i = 0; i < rows.size(); ++i) {
    TraceRow& r = rows[i];
    r.t = 0.01 * double(i);
    r.theta_true = 0.2;
    r.theta_kf = 0.2 + (r.t < 3.0 ? 0.1 : 0.0);  // 0.1 rad off until 3 s
    if (i == 400) r.theta_kf = 0.2 + 0.05;       // a blip at 4.0 s restarts the hold
  }
  lt::sim::MetricsOptions o;
  EXPECT_FALSE(lt::sim::compute_metrics(rows, o).pitch_reconvergence_time.has_value());
  o.pitch_event_time = 2.0;
  const auto m = lt::sim::compute_metrics(rows, o);
  ASSERT_TRUE(m.pitch_reconvergence_time.has_value());
  EXPECT_NEAR(*m.pitch_reconvergence_time, 4.01 - 2.0, 1e-9);  // held from 4.01 s for 1 s
  EXPECT_NEAR(m.max_abs_pitch_error_kf, 0.1, 1e-12);
  o.pitch_event_time = 9.5;  // not enough run left for the 1 s hold
  EXPECT_FALSE(lt::sim::compute_metrics(rows, o).pitch_reconvergence_time.has_value());
}

// ---- closed loop ------------------------------------------------------------------------------

ClosedLoopOptions options(ControllerKind kind = ControllerKind::lpv) {
  ClosedLoopOptions o;
  o.controller = kind;
  o.gains = shipped_gains(kind);
  o.kalman.r = std::pow(0.15 / 9.81, 2);  // the scenarios' accelerometer noise, eq. (25)
  return o;
}

struct LoopRun {
  std::vector<TraceRow> rows;
  std::uint64_t imu_gaps = 0;
  double max_abs_roll = 0;      ///< [rad]
  double max_wheel_target = 0;  ///< max |wheel speed target| [rad/s]
  bool finite = true;           ///< every command, estimate and pose finite
};

LoopRun run(const lt::io::Scenario& s, const ClosedLoopOptions& o) {
  ClosedLoop loop(s, o);
  LoopRun r;
  while (!loop.finished()) {
    const TraceRow& row = loop.step();
    r.rows.push_back(row);
    r.finite &= std::isfinite(row.v_cmd) && std::isfinite(row.omega_cmd) &&
                std::isfinite(row.theta_hat) && std::isfinite(row.theta_kf) &&
                std::isfinite(row.x) && std::isfinite(row.y) && std::isfinite(row.wheel_left) &&
                std::isfinite(row.wheel_right);
    r.max_abs_roll = std::max(r.max_abs_roll, std::abs(loop.plant().state().roll));
    r.max_wheel_target =
        std::max({r.max_wheel_target, std::abs(row.wheel_left), std::abs(row.wheel_right)});
  }
  r.imu_gaps = loop.imu_gaps();
  return r;
}

/// max over rows with t in [t0, t1) of f(row).
template <typename F>
double max_over(const std::vector<TraceRow>& rows, double t0, double t1, F f) {
  double m = -INFINITY;
  for (const auto& r : rows)
    if (r.t >= t0 - 1e-9 && r.t < t1 - 1e-9) m = std::max(m, f(r));
  return m;
}

double pitch_error(const TraceRow& r) {
  return std::abs(r.theta_kf - r.theta_true);
}

void report(const char* name, const char* what, double value) {
  std::printf("[fault] %s: %s = %.4g\n", name, what, value);
  ::testing::Test::RecordProperty(std::string(name) + "." + what, std::to_string(value));
}

// Expectation of imu_dropout.yaml: the estimators coast, the command stays safe, the error
// stays bounded, and the Kalman pitch re-converges when the samples return.
TEST(FaultClosedLoop, ImuDropoutCoastsTracksAndRecovers) {
  const auto sc = fault_scenario("imu_dropout");
  const ImuFault& f = sc.imu.faults.at(0);
  const LoopRun r = run(sc, options());
  ASSERT_TRUE(r.finite);
  EXPECT_EQ(r.imu_gaps, 1u);
  // Coasting: the pitch fed to the controller is held through the gap (no samples).
  const double held_min =
      -max_over(r.rows, f.start + 0.02, f.end(), [](auto& x) { return -x.theta_kf; });
  const double held_max =
      max_over(r.rows, f.start + 0.02, f.end(), [](auto& x) { return x.theta_kf; });
  EXPECT_EQ(held_min, held_max);
  // The truth changed meanwhile (the robot drove onto the ramp): the fault is real.
  const double true_change =
      max_over(r.rows, f.start, f.end(), [](auto& x) { return x.theta_true; }) -
      (-max_over(r.rows, f.start, f.end(), [](auto& x) { return -x.theta_true; }));
  EXPECT_GT(true_change, 10 * kDeg);
  // Safe command: within the wheel limit (15 rad/s) and close to the feedforward.
  const double kMaxWheel = sc.robot.wheel_max_speed + 1e-9;  // [rad/s]
  EXPECT_LE(r.max_wheel_target, kMaxWheel);
  const double kCommandExcess = 0.15;  // max |v_cmd - v_r0| during the gap [m/s]
  EXPECT_LT(max_over(r.rows, f.start, f.end(), [](auto& x) { return std::abs(x.v_cmd - x.v_r0); }),
            kCommandExcess);
  // Bounded tracking error over the whole run.
  const double kMaxAlongTrack = 0.05, kMaxCrossTrack = 0.01;  // [m]
  const double e1 = max_over(r.rows, 0, 1e9, [](auto& x) { return std::abs(x.e1); });
  EXPECT_LT(e1, kMaxAlongTrack);
  EXPECT_LT(max_over(r.rows, 0, 1e9, [](auto& x) { return std::abs(x.e2); }), kMaxCrossTrack);
  // The first returning sample resets the held pitch to the accelerometer's without kicking
  // the bias estimate (the coast adds no pitch-bias correlation).
  const TraceRow* before = nullptr;
  const TraceRow* after = nullptr;
  for (const auto& x : r.rows) {
    if (x.t < f.end() - 0.005) before = &x;
    if (!after && x.t >= f.end() - 0.005) after = &x;  // the step that consumed it
  }
  ASSERT_TRUE(before && after);
  EXPECT_LT(std::abs(after->theta_kf - after->theta_true), 2 * kDeg);  // was ~18 deg off
  EXPECT_LT(std::abs(after->bias_hat - before->bias_hat), 0.01);       // [rad/s]
  // Recovery: within 1 deg for 1 s, within 4 s of the samples returning. Over seeds 1-20 the
  // median is 0.32 s and the worst 3.41 s: the pitch estimate's jump back steps the compensated
  // speed, the robot accelerates, the accelerometer sees it and the paper's q = 0.01 lets the
  // bias absorb it for ~0.3 s; the 30 -> 15 deg crease then breaks the 1 s hold.
  lt::sim::MetricsOptions mo;
  mo.pitch_event_time = f.end();
  const auto m = lt::sim::compute_metrics(r.rows, mo);
  ASSERT_TRUE(m.pitch_reconvergence_time.has_value());
  const double kReconvergence = 4.0;  // [s]
  EXPECT_LT(*m.pitch_reconvergence_time, kReconvergence);
  report("imu_dropout", "max_pitch_error_in_gap_deg",
         max_over(r.rows, f.start, f.end(), pitch_error) / kDeg);
  report("imu_dropout", "max_abs_e1_m", e1);
  report("imu_dropout", "pitch_reconvergence_time_s", *m.pitch_reconvergence_time);
}

// Expectation of gyro_bias_step.yaml: the filter re-estimates the bias and its pitch
// re-converges; the gyro-only pitch cannot.
TEST(FaultClosedLoop, GyroBiasStepReconverges) {
  const auto sc = fault_scenario("gyro_bias_step");
  const ImuFault& f = sc.imu.faults.at(0);
  const LoopRun r = run(sc, options());
  ASSERT_TRUE(r.finite);
  lt::sim::MetricsOptions mo;
  mo.pitch_event_time = f.start;
  const auto m = lt::sim::compute_metrics(r.rows, mo);
  ASSERT_TRUE(m.pitch_reconvergence_time.has_value());
  const double kReconvergence = 2.0;  // [s], pitch within 1 deg for 1 s
  EXPECT_LT(*m.pitch_reconvergence_time, kReconvergence);
  // Mean bias estimate over the next 3 s (flat plateau) vs the new true bias (paper sign).
  double sum_hat = 0, sum_true = 0;
  int n = 0;
  for (const auto& x : r.rows)
    if (x.t >= f.start + 1.0 && x.t < f.start + 4.0)
      sum_hat += x.bias_hat, sum_true += x.bias_true, ++n;
  ASSERT_GT(n, 0);
  const double kBiasTol = 0.02;                     // [rad/s]
  EXPECT_NEAR(sum_true / n, -(0.015 + 0.1), 0.01);  // the step is in the truth (paper sign)
  EXPECT_NEAR(sum_hat / n, sum_true / n, kBiasTol);
  // The gyro-only pitch drifts at (about) the new bias.
  const auto at = [&](double t) {
    for (const auto& x : r.rows)
      if (x.t >= t) return x.theta_gyro - x.theta_true;
    return 0.0;
  };
  EXPECT_GT(std::abs(at(f.start + 4.0) - at(f.start)), 0.08 * 4.0);  // [rad]
  report("gyro_bias_step", "pitch_reconvergence_time_s", *m.pitch_reconvergence_time);
  report("gyro_bias_step", "mean_bias_error_rad_s", sum_hat / n - sum_true / n);
  report("gyro_bias_step", "max_pitch_error_after_step_deg",
         max_over(r.rows, f.start, f.start + 3.0, pitch_error) / kDeg);
}

// Expectation of accel_spikes.yaml: the paper's tuning (no innovation gate) lets each spike
// through with the Kalman gain; the gated filter rejects them. The jump is measured against
// the same run without the faults (same seed, same noise): |theta_kf(spikes) - theta_kf(clean)|.
TEST(FaultClosedLoop, AccelerometerSpikesMoveTheGatedFilterByLessThanTwoDegrees) {
  const auto sc = fault_scenario("accel_spikes");
  auto clean_sc = sc;
  clean_sc.imu.faults.clear();
  const double t0 = sc.imu.faults.front().start - 0.1, t1 = sc.imu.faults.back().end() + 0.5;
  const auto jump = [&](const ClosedLoopOptions& o) {
    const LoopRun a = run(sc, o), b = run(clean_sc, o);
    EXPECT_TRUE(a.finite && b.finite);
    double m = 0;
    for (std::size_t i = 0; i < a.rows.size() && i < b.rows.size(); ++i)
      if (a.rows[i].t >= t0 && a.rows[i].t < t1)
        m = std::max(m, std::abs(a.rows[i].theta_kf - b.rows[i].theta_kf));
    return std::make_pair(m, max_over(a.rows, t0, t1, pitch_error));
  };
  auto paper = options();
  auto gated = options();
  gated.kalman.innovation_gate = 9.0;  // 3 sigma on nu^2 / S
  const auto [jump_paper, err_paper] = jump(paper);
  const auto [jump_gated, err_gated] = jump(gated);
  const double kGatedJump = 2.0 * kDeg;   // [rad]
  const double kPaperJump = 10.0 * kDeg;  // [rad]: what the paper's tuning meets
  EXPECT_LT(jump_gated, kGatedJump);
  EXPECT_LT(err_gated, kGatedJump);  // and the gated estimate stays near the truth there
  EXPECT_LT(jump_paper, kPaperJump);
  EXPECT_GT(jump_paper, jump_gated);
  report("accel_spikes", "jump_paper_tuning_deg", jump_paper / kDeg);
  report("accel_spikes", "jump_gated_deg", jump_gated / kDeg);
  report("accel_spikes", "max_pitch_error_gated_deg", err_gated / kDeg);
}

// Expectation of low_friction_ramp.yaml: slip on the climb patch and a slide down the slippery
// descent; no NaN, no wind-up, bounded errors, recovery on the flat.
TEST(FaultClosedLoop, LowFrictionPatchesSlipButTheRobotRecoversOnTheFlat) {
  const auto sc = fault_scenario("low_friction_ramp");
  const LoopRun r = run(sc, options());
  ASSERT_TRUE(r.finite);
  EXPECT_LE(r.max_wheel_target, sc.robot.wheel_max_speed + 1e-9);
  // The fault acts: the robot slides down the descent faster than commanded.
  const double slide = max_over(r.rows, 0, 1e9, [](auto& x) { return x.ground_speed - x.v_r0; });
  EXPECT_GT(slide, 0.3);  // [m/s]
  const double kMaxAlongTrack = 1.0,
               kMaxCrossTrack = 0.05;  // [m]: it overtakes the reference sliding down
  const double e1 = max_over(r.rows, 0, 1e9, [](auto& x) { return std::abs(x.e1); });
  EXPECT_LT(e1, kMaxAlongTrack);
  EXPECT_LT(max_over(r.rows, 0, 1e9, [](auto& x) { return std::abs(x.e2); }), kMaxCrossTrack);
  // Recovered on the flat after the descent, until the reference ends (22.9 s).
  const double kRecovered = 0.02;  // [m]
  EXPECT_LT(max_over(r.rows, 20.0, 22.5,
                     [](auto& x) { return std::max(std::abs(x.e1), std::abs(x.e2)); }),
            kRecovered);
  // No wind-up: once recovered the command is the feedforward again.
  EXPECT_LT(max_over(r.rows, 20.0, 22.5, [](auto& x) { return std::abs(x.v_cmd - x.v_r0); }), 0.05);
  report("low_friction_ramp", "max_slide_speed_excess_m_s", slide);
  report("low_friction_ramp", "max_abs_e1_m", e1);
}

// Expectation of too_steep_ramp.yaml: the weak-motor robot stalls on the 30 deg ramp; the
// command stays bounded while it is stalled, and it tracks again once the reference comes back.
TEST(FaultClosedLoop, TooSteepRampStallsWithoutWindUpAndRecoversOnTheFlat) {
  const auto sc = fault_scenario("too_steep_ramp");
  const LoopRun r = run(sc, options());
  ASSERT_TRUE(r.finite);
  // Stalled: from 6 s to 16 s the robot stays below x = 1.6 m while the reference is far ahead.
  EXPECT_LT(max_over(r.rows, 6.0, 16.0, [](auto& x) { return x.x; }), 1.6);
  EXPECT_GT(max_over(r.rows, 6.0, 16.0, [](auto& x) { return std::abs(x.e1); }), 1.0);
  // Bounded: wheel targets never exceed the limit even with an along-track error of ~2 m.
  EXPECT_LE(r.max_wheel_target, sc.robot.wheel_max_speed + 1e-9);
  // Sideways on the 30 deg slope while turning, it rolls by the slope, far from tipping over
  // sideways (atan(0.17 / 0.062) = 70 deg for the default geometry).
  EXPECT_LT(r.max_abs_roll, 40 * kDeg);
  // Recovered on the flat: the last 6 s of the run track within 2 cm, and the command is
  // the feedforward again (nothing wound up while stalled).
  const double t_end = r.rows.back().t;
  const double kRecovered = 0.02, kHeading = 0.05;  // [m], [rad]
  EXPECT_LT(max_over(r.rows, t_end - 6.0, 1e9,
                     [](auto& x) { return std::max(std::abs(x.e1), std::abs(x.e2)); }),
            kRecovered);
  EXPECT_LT(max_over(r.rows, t_end - 6.0, 1e9, [](auto& x) { return std::abs(x.e3); }), kHeading);
  EXPECT_LT(max_over(r.rows, t_end - 6.0, 1e9, [](auto& x) { return std::abs(x.v_cmd - x.v_r0); }),
            0.05);
  // Time from the largest error to being within 2 cm again.
  double t_recover = NAN;
  for (auto it = r.rows.rbegin(); it != r.rows.rend(); ++it)
    if (std::max(std::abs(it->e1), std::abs(it->e2)) >= kRecovered) {
      t_recover = it->t;
      break;
    }
  report("too_steep_ramp", "max_abs_e1_m",
         max_over(r.rows, 0, 1e9, [](auto& x) { return std::abs(x.e1); }));
  report("too_steep_ramp", "last_time_outside_2cm_s", t_recover);
}

// Expectation of big_push.yaml: twice the paper's push; the robot stays upright and recovers.
class BigPush : public ::testing::TestWithParam<ControllerKind> {};

TEST_P(BigPush, RecoversWithinSixSeconds) {
  const auto sc = fault_scenario("big_push");
  const LoopRun r = run(sc, options(GetParam()));
  ASSERT_TRUE(r.finite);
  EXPECT_LT(r.max_abs_roll, 20 * kDeg);
  EXPECT_LE(r.max_wheel_target, sc.robot.wheel_max_speed + 1e-9);
  const auto m = lt::sim::compute_metrics(r.rows, lt::sim::MetricsOptions{});
  ASSERT_TRUE(m.recovery_time.has_value()) << "never settled after the push";
  const double kRecovery = 6.0;       // [s]
  const double kMaxCrossTrack = 0.6;  // [m]
  EXPECT_LT(*m.recovery_time, kRecovery);
  EXPECT_LT(m.max_abs_e2, kMaxCrossTrack);
  const std::string name = std::string("big_push_") + to_string(GetParam());
  report(name.c_str(), "recovery_time_s", *m.recovery_time);
  report(name.c_str(), "max_abs_e2_m", m.max_abs_e2);
}

INSTANTIATE_TEST_SUITE_P(FaultClosedLoop, BigPush,
                         ::testing::Values(ControllerKind::lpv, ControllerKind::nonlinear,
                                           ControllerKind::linear),
                         [](const auto& info) { return std::string(to_string(info.param)); });

}  // namespace
