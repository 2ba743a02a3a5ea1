// Creases (issue 16 part 5): eq. (11) compensates with the chassis pitch, but at a slope change
// the chassis (on the driven wheels and a caster 0.33 m ahead) is pitched by the secant slope
// between the two contacts, not by the slope under the driven wheels, which set the ground speed
// (v cos(theta_wheels)). On paper_ramps and paper_curve, with the true pitch (so only the
// geometry differs), the ground-speed error |ground speed - v_r0| is measured near the creases
// for: no compensation, the chassis pitch (the paper), and the chassis pitch recorded half a
// wheelbase back along the wheel odometry (wheel_slope.hpp, lpv_sim --wheel-slope), and again
// with the Kalman pitch. "Near a crease": the surface along the heading changes slope somewhere
// from 0.1 m behind the axle to 0.1 m beyond the caster (the span where chassis and wheels can
// disagree). Figures are printed for docs/experiments.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "lpv_tracker/wheel_slope.hpp"
#include "shipped_config.hpp"

namespace lt = lpv_tracker;
using lt::sim::test::shipped_gains;
using lt::sim::test::shipped_scenario;
using lt::sim::ClosedLoop;
using lt::sim::ClosedLoopOptions;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kBehind = 0.1, kBeyond = 0.1;  // [m] around the wheel-caster span
constexpr double kSlopeChange = 0.5 * kDeg;     // a change of slope larger than this

enum class Mode { none, chassis, wheels };

struct CreaseFigures {
  double rms_speed_error = 0;       ///< [m/s] near creases
  double rms_speed_error_away = 0;  ///< [m/s] elsewhere (reference running)
  double max_chassis_vs_wheels = 0; ///< max |chassis pitch - slope under the wheels| [rad]
  double max_delayed_vs_wheels = 0; ///< max |delayed chassis pitch - slope under the wheels|
  double crease_time = 0;           ///< [s] spent near creases
};

CreaseFigures measure(const std::string& name, Mode mode, lt::sim::EstimatorKind est) {
  const auto sc = shipped_scenario(name);
  ClosedLoopOptions o;
  o.gains = shipped_gains(lt::sim::ControllerKind::lpv);
  o.kalman.r = std::pow(sc.imu.accel_noise_std / 9.81, 2);  // eq. (25)
  o.estimator = est;
  o.tilt_mode = mode == Mode::none ? lt::TiltCompensationMode::off
                                   : lt::TiltCompensationMode::feedforward_only;
  o.wheel_slope = mode == Mode::wheels;
  ClosedLoop loop(sc, o);
  const lt::sim::TerrainMap& map = loop.plant().terrain();
  const double caster = sc.robot.caster_position.x();
  lt::WheelSlopeDelay<double> delayed(lt::WheelSlopeConfig<double>{0.5 * caster});
  delayed.reset(loop.plant().state().pitch);
  double last = 0.5 * (loop.plant().state().left.angle + loop.plant().state().right.angle);
  CreaseFigures f;
  double sum_near = 0, sum_away = 0;
  long n_near = 0, n_away = 0;
  while (!loop.finished()) {
    const lt::sim::TraceRow& row = loop.step();  // the state before this period's advance
    const lt::sim::PlantState& st = loop.plant().state();
    const double psi = st.yaw, c = std::cos(psi), s = std::sin(psi);
    const double wheels = map.surface_at(st.position.x(), st.position.y()).slope_along(psi);
    bool near = false;
    for (double d = -kBehind; d <= caster + kBeyond + 1e-9 && !near; d += 0.01)
      near = std::abs(map.surface_at(st.position.x() + d * c, st.position.y() + d * s)
                          .slope_along(psi) -
                      wheels) > kSlopeChange;
    const double angle = 0.5 * (st.left.angle + st.right.angle);
    const double theta_delayed = delayed.update(sc.robot.wheel_radius * (angle - last), st.pitch);
    last = angle;
    if (row.v_r0 <= 0.0 || st.push_active) continue;  // the reference has ended, or a push
    const double e = st.ground_speed - row.v_r0;
    if (near) {
      sum_near += e * e;
      ++n_near;
      f.max_chassis_vs_wheels = std::max(f.max_chassis_vs_wheels, std::abs(st.pitch - wheels));
      f.max_delayed_vs_wheels = std::max(f.max_delayed_vs_wheels, std::abs(theta_delayed - wheels));
    } else {
      sum_away += e * e;
      ++n_away;
    }
  }
  f.rms_speed_error = std::sqrt(sum_near / std::max(n_near, 1L));
  f.rms_speed_error_away = std::sqrt(sum_away / std::max(n_away, 1L));
  f.crease_time = n_near * sc.control_dt;
  return f;
}

void report(const std::string& what, const CreaseFigures& f) {
  ::testing::Test::RecordProperty(what + "_rms_mm_s", std::to_string(1e3 * f.rms_speed_error));
  std::printf(
      "[creases] %-28s rms |v - v_r0| near creases %6.2f mm/s (%.1f s), elsewhere %6.2f mm/s; "
      "max |chassis - wheels| %5.1f deg, max |delayed - wheels| %5.1f deg\n",
      what.c_str(), 1e3 * f.rms_speed_error, f.crease_time, 1e3 * f.rms_speed_error_away,
      f.max_chassis_vs_wheels / kDeg, f.max_delayed_vs_wheels / kDeg);
}

class Creases : public ::testing::TestWithParam<std::string> {};

TEST_P(Creases, TheSlopeUnderTheWheelsCompensatesBetterThanTheChassisPitch) {
  const std::string name = GetParam();
  const auto truth = lt::sim::EstimatorKind::truth, kf = lt::sim::EstimatorKind::kalman;
  const CreaseFigures none = measure(name, Mode::none, truth);
  const CreaseFigures chassis = measure(name, Mode::chassis, truth);
  const CreaseFigures wheels = measure(name, Mode::wheels, truth);
  const CreaseFigures chassis_kf = measure(name, Mode::chassis, kf);
  const CreaseFigures wheels_kf = measure(name, Mode::wheels, kf);
  report(name + " none/truth", none);
  report(name + " chassis/truth", chassis);
  report(name + " wheels/truth", wheels);
  report(name + " chassis/kf", chassis_kf);
  report(name + " wheels/kf", wheels_kf);
  ASSERT_GT(chassis.crease_time, 1.0);  // [s] the scenario has creases
  // The geometry: the chassis pitch is off the slope under the wheels by a large part of a
  // 15 deg step; half a wheelbase later it is off by at most about half of it.
  EXPECT_GT(chassis.max_chassis_vs_wheels, 10 * kDeg);
  EXPECT_LT(wheels.max_delayed_vs_wheels, chassis.max_chassis_vs_wheels);
  // The ground speed near creases: better than both the chassis pitch and no compensation.
  EXPECT_LT(wheels.rms_speed_error, chassis.rms_speed_error);
  EXPECT_LT(wheels.rms_speed_error, none.rms_speed_error);
  EXPECT_LT(wheels_kf.rms_speed_error, chassis_kf.rms_speed_error);
}

INSTANTIATE_TEST_SUITE_P(PaperScenarios, Creases,
                         ::testing::Values(std::string("paper_ramps"), std::string("paper_curve")));

}  // namespace
