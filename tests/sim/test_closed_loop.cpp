// Closed-loop checks on the ODE plant: every controller tracks the paper's ramp experiment,
// the fused pitch beats the accelerometer alone, tilt compensation and tilt-corrected odometry
// help on ramps, and runs are deterministic in the seed.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "lpv_tracker/sim/metrics.hpp"
#include "shipped_config.hpp"

namespace lt = lpv_tracker;
using lt::sim::test::run_rows;
using lt::sim::test::shipped_gains;
using lt::sim::test::shipped_scenario;
using lt::sim::ClosedLoop;
using lt::sim::ClosedLoopOptions;
using lt::sim::ControllerKind;
using lt::sim::TraceRow;

namespace {

ClosedLoopOptions options(ControllerKind kind) {
  ClosedLoopOptions o;
  o.controller = kind;
  o.gains = shipped_gains(kind);
  o.kalman.r = std::pow(0.15 / 9.81, 2);  // the scenarios' accelerometer noise, eq. (25)
  return o;
}

lt::sim::Metrics metrics(const std::vector<TraceRow>& rows) {
  return lt::sim::compute_metrics(rows, lt::sim::MetricsOptions{});
}

}  // namespace

class EveryController : public ::testing::TestWithParam<ControllerKind> {};

// paper_ramps: +-30 deg ramps, speed changes, 0.5 m arcs and a 45 N sideways push. Bounds: a few cm
// RMS, the push's peak cross-track error well under the 0.6 m the ramps leave on each side.
TEST_P(EveryController, TracksThePaperRampsWithBoundedErrors) {
  const auto rows = run_rows(shipped_scenario("paper_ramps"), options(GetParam()));
  const auto m = metrics(rows);
  const double kRmsPosition = 0.03;    // [m]
  const double kRmsHeading = 0.10;     // [rad]
  const double kMaxCrossTrack = 0.25;  // [m]
  EXPECT_LT(m.rms_e1, kRmsPosition);
  EXPECT_LT(m.rms_e2, kRmsPosition);
  EXPECT_LT(m.rms_e3, kRmsHeading);
  EXPECT_LT(m.max_abs_e2, kMaxCrossTrack);
  ASSERT_TRUE(m.recovery_time.has_value()) << "never settled after the push";
  EXPECT_LT(*m.recovery_time, 5.0);  // [s]
  // It ends where the reference ends, and climbed the plateau on the way (z ~ 0.79 m).
  const TraceRow& last = rows.back();
  EXPECT_LT(std::hypot(last.x - last.x_r, last.y - last.y_r), 0.05);
  double z_max = 0;
  for (const auto& r : rows) z_max = std::max(z_max, r.z);
  EXPECT_NEAR(z_max, 0.79, 0.05);
  for (const auto& r : rows) ASSERT_TRUE(std::isfinite(r.v_cmd) && std::isfinite(r.omega_cmd));
}

INSTANTIATE_TEST_SUITE_P(ClosedLoop, EveryController,
                         ::testing::Values(ControllerKind::lpv, ControllerKind::nonlinear,
                                           ControllerKind::linear),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(ClosedLoop, KalmanPitchBeatsAccelerometerAndGyroAlone) {
  const auto m = metrics(run_rows(shipped_scenario("paper_ramps"), options(ControllerKind::lpv)));
  EXPECT_LT(m.pitch_rmse_kf, m.pitch_rmse_accel);
  EXPECT_LT(m.pitch_rmse_kf, m.pitch_rmse_gyro);
  EXPECT_DOUBLE_EQ(m.pitch_rmse, m.pitch_rmse_kf);  // the filter is what the controller saw
}

TEST(ClosedLoop, TiltCompensationReducesTheAlongTrackLagOnRamps) {
  const auto s = shipped_scenario("paper_ramps");
  auto with = options(ControllerKind::lpv);
  auto without = with;
  without.tilt_mode = lt::TiltCompensationMode::off;
  const auto m_with = metrics(run_rows(s, with));
  const auto m_without = metrics(run_rows(s, without));
  EXPECT_LT(m_with.rms_e1, m_without.rms_e1);
  ASSERT_TRUE(m_with.ground_speed_rms_error && m_without.ground_speed_rms_error);
  EXPECT_LT(*m_with.ground_speed_rms_error, *m_without.ground_speed_rms_error);
}

// Wheel odometry on the ramps: without the cos(theta) correction it overestimates the ground
// distance rolled on each slope, so the true position drifts from the reference.
TEST(ClosedLoop, TiltCorrectedOdometryEndsCloserToTheReference) {
  const auto s = shipped_scenario("paper_ramps");
  auto plain = options(ControllerKind::lpv);
  plain.pose_source = lt::sim::PoseSource::odometry;
  auto tilted = plain;
  tilted.pose_source = lt::sim::PoseSource::odometry_tilt;
  const auto true_error = [](const std::vector<TraceRow>& rows) {
    const TraceRow& r = rows.back();
    return std::hypot(r.x - r.x_r, r.y - r.y_r);
  };
  EXPECT_LT(true_error(run_rows(s, tilted)), true_error(run_rows(s, plain)));
}

TEST(ClosedLoop, SameSeedGivesAnIdenticalTraceAndAnotherSeedDoesNot) {
  auto s = shipped_scenario("short_test");
  const auto o = options(ControllerKind::lpv);
  const auto a = run_rows(s, o);
  const auto b = run_rows(s, o);
  ASSERT_EQ(a.size(), b.size());
  std::string ta, tb;
  for (const auto& r : a) lt::sim::append_csv(r, ta);
  for (const auto& r : b) lt::sim::append_csv(r, tb);
  EXPECT_EQ(ta, tb);
  s.seed += 1;
  std::string tc;
  for (const auto& r : run_rows(s, o)) lt::sim::append_csv(r, tc);
  EXPECT_NE(ta, tc);
}

TEST(ClosedLoop, TraceColumnsMatchTheRowWriter) {
  TraceRow r;
  std::string line;
  lt::sim::append_csv(r, line);
  const auto commas = std::count(line.begin(), line.end(), ',');
  EXPECT_EQ(std::size_t(commas + 1), lt::sim::trace_columns().size());
}

TEST(ClosedLoop, RejectsAFixedGainWithANonZeroK1) {
  auto o = options(ControllerKind::linear);
  o.gains.K1(1, 1) = 1.0;
  EXPECT_THROW(ClosedLoop(shipped_scenario("short_test"), o), std::invalid_argument);
}

// compute_metrics on rows with known answers.
TEST(Metrics, RmsAndRecoveryTimeOnSyntheticRows) {
  std::vector<TraceRow> rows(1000);  // 10 s at 100 Hz
  for (std::size_t i = 0; i < rows.size(); ++i) {
    TraceRow& r = rows[i];
    r.t = 0.01 * double(i);
    r.e1 = 0.01;                                  // rms 0.01
    r.e2 = (i % 2 == 0) ? 0.03 : -0.03;           // rms 0.03 until the push
    r.push_active = (i >= 200 && i < 220);        // push 2.0 .. 2.2 s
    if (i >= 220) r.e2 = i < 500 ? 0.05 : 0.001;  // settled from 5.0 s on
    r.theta_true = 0.1;
    r.theta_kf = 0.1 + 0.02;  // pitch rmse 0.02
  }
  const auto m = lt::sim::compute_metrics(rows, lt::sim::MetricsOptions{});
  EXPECT_NEAR(m.rms_e1, 0.01, 1e-12);
  EXPECT_NEAR(m.pitch_rmse_kf, 0.02, 1e-12);
  EXPECT_NEAR(m.max_abs_e2, 0.05, 1e-12);
  ASSERT_TRUE(m.recovery_time.has_value());
  EXPECT_NEAR(*m.recovery_time, 5.0 - 2.2, 1e-9);
  EXPECT_NEAR(m.duration_s, 10.0, 1e-12);
}
