// The odometry-aided inclination filter on the ODE plant (issue 15): its pitch targets on the
// paper scenarios, its consistency (NEES of roll/pitch, NIS of the gravity measurement), and
// wheel-slip detection on the low-friction ramp. Odometry is the plant's wheel encoder rates
// read with each IMU sample, not the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "lpv_tracker/calibration/consistency.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "lpv_tracker/sim/metrics.hpp"
#include "shipped_config.hpp"

namespace lt = lpv_tracker;
using lt::sim::test::shipped_gains;
using lt::sim::test::shipped_scenario;
using lt::sim::ClosedLoop;
using lt::sim::ClosedLoopOptions;
using lt::sim::TraceRow;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// lpv_sim's defaults: the LPV controller on the paper's gains, the Kalman pitch feeding it.
ClosedLoopOptions options(const lt::io::Scenario& s) {
  ClosedLoopOptions o;
  o.gains = shipped_gains(lt::sim::ControllerKind::lpv);
  o.kalman.r = lt::sim::kalman_r_from_accel_noise(s.imu.accel_noise_std);
  o.inclination.accel_noise_std = s.imu.accel_noise_std;
  return o;
}

std::vector<TraceRow> run(const lt::io::Scenario& s, const ClosedLoopOptions& o) {
  ClosedLoop loop(s, o);
  std::vector<TraceRow> rows;
  while (!loop.finished()) rows.push_back(loop.step());
  return rows;
}

class PaperScenario : public ::testing::TestWithParam<const char*> {};

// Targets of issue 15 over the whole run (start, push and stop included): pitch RMSE <= 0.4 deg,
// max |error| <= 3 deg; the paper's filter on the same run for comparison.
TEST_P(PaperScenario, InclinationPitchMeetsTheTargets) {
  const lt::io::Scenario s = shipped_scenario(GetParam());
  const auto rows = run(s, options(s));
  const lt::sim::Metrics m = lt::sim::compute_metrics(rows, lt::sim::MetricsOptions{});
  std::printf("%s: inclination pitch RMSE %.3f deg, max %.3f deg, roll RMSE %.3f deg, slip %.2f s; "
              "paper KF RMSE %.3f deg, max %.3f deg\n",
              GetParam(), m.pitch_rmse_incl / kDeg, m.max_abs_pitch_error_incl / kDeg,
              m.roll_rmse_incl / kDeg, m.incl_slip_time, m.pitch_rmse_kf / kDeg,
              m.max_abs_pitch_error_kf / kDeg);
  EXPECT_LE(m.pitch_rmse_incl, 0.4 * kDeg);
  EXPECT_LE(m.max_abs_pitch_error_incl, 3.0 * kDeg);
  EXPECT_LT(m.pitch_rmse_incl, m.pitch_rmse_kf);
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperScenario, ::testing::Values("paper_ramps", "paper_curve"));

// Consistency on paper_ramps: a copy of the filter fed the same IMU samples and wheel rates as
// the loop's, its (roll, pitch) error against the plant's with its own covariance (NEES, 2 dof)
// and its gravity-measurement NIS (3 dof). Not over-confident: at most 5 % of the NEES values
// above the 99 % chi-square point (1 % if consistent), mean NIS and NEES below twice their dof.
TEST(InclinationConsistency, NeesAndNisOnPaperRamps) {
  const lt::io::Scenario s = shipped_scenario("paper_ramps");
  ClosedLoopOptions o = options(s);
  ClosedLoop loop(s, o);
  lt::InclinationFilterConfig<double> c = o.inclination;
  c.imu_position = s.imu.position;
  c.axle_height = s.robot.wheel_radius;
  c.init_from_accel = false;
  c.initial_pitch = loop.plant().state().pitch;
  c.initial_roll = loop.plant().state().roll;
  lt::InclinationFilter<double> f(c);
  double last_t = 0;
  bool first = true;
  double nees_sum = 0, nis_sum = 0;
  std::size_t n_nees = 0, n_nis = 0, n_over = 0;
  const double nees99 = lt::calibration::chi_square_quantile(0.99, 2);
  while (!loop.finished()) {
    const TraceRow& r = loop.step();
    for (const lt::sim::StampedImuSample& m : loop.last_imu_samples()) {
      const auto odo = lt::odometry_from_wheel_rates(m.wheel_left_rate, m.wheel_right_rate,
                                                     s.robot.wheel_radius);
      const double dt = first ? 0.0 : m.time - last_t;
      first = false;
      last_t = m.time;
      const lt::PitchEstimate<double>& e = f.update_with_odometry(m.measured, odo, dt);
      if (e.measurement_used) {
        nis_sum += f.nis();
        ++n_nis;
      }
    }
    ASSERT_DOUBLE_EQ(f.estimate().pitch, r.theta_incl) << "the copy differs from the loop's";
    const Eigen::Vector2d err(r.roll_incl - r.roll_true, r.theta_incl - r.theta_true);
    const Eigen::Matrix2d P = f.angle_covariance();
    const double nees = err.dot(P.inverse() * err);
    nees_sum += nees;
    n_over += nees > nees99 ? 1 : 0;
    ++n_nees;
  }
  const double mean_nees = nees_sum / double(n_nees), mean_nis = nis_sum / double(n_nis);
  const double over = double(n_over) / double(n_nees);
  std::printf("paper_ramps: mean NEES %.3f (2 dof), above chi2(2, 0.99) %.2f %%; mean NIS %.3f "
              "(3 dof) over %zu measurements\n",
              mean_nees, 100 * over, mean_nis, n_nis);
  EXPECT_LE(over, 0.05);
  EXPECT_LT(mean_nees, 4.0);
  EXPECT_LT(mean_nis, 6.0);
}

// low_friction_ramp: the wheels slip on a mu = 0.6 patch of the climb and skid on the mu = 0.5
// descent. The filter flags slip while the encoders and the chassis disagree, and its pitch
// stays within the 3 deg target all along.
TEST(InclinationSlip, FlaggedAndBridgedOnTheLowFrictionRamp) {
  const lt::io::Scenario s = shipped_scenario("faults/low_friction_ramp");
  ClosedLoop loop(s, options(s));
  std::size_t slipping = 0, flagged_while_slipping = 0, flagged = 0;
  double max_err = 0;
  while (!loop.finished()) {
    const lt::sim::PlantState& st = loop.plant().state();
    const double wheel = s.robot.wheel_radius * (st.left.speed + st.right.speed) / 2;
    const bool slip_true = std::abs(wheel - st.velocity_body.x()) > 0.1;  // [m/s]
    const TraceRow& r = loop.step();
    slipping += slip_true ? 1 : 0;
    flagged += r.incl_slip ? 1 : 0;
    flagged_while_slipping += slip_true && r.incl_slip ? 1 : 0;
    max_err = std::max(max_err, std::abs(r.theta_incl - r.theta_true));
  }
  std::printf("low_friction_ramp: %zu periods of true slip (> 0.1 m/s), %zu flagged, %zu of them "
              "during the true slip; max pitch error %.3f deg\n",
              slipping, flagged, flagged_while_slipping, max_err / kDeg);
  EXPECT_GT(slipping, 0u) << "the scenario no longer slips";
  EXPECT_GT(flagged_while_slipping, 0u);
  EXPECT_LE(max_err, 3.0 * kDeg);
}

}  // namespace
