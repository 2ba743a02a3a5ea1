// Turning on slopes (issue 16): a circle on 20 and 30 deg planes against the same circle on flat
// ground, and a traverse across a 20 deg side slope, for every controller, with the body-rate
// conversion (body_rate.hpp) and the true pitch and roll, or the inclination filter's.
//
// Bounds, from the physics rather than from the runs:
// - friction 1.0 exceeds tan(30 deg) = 0.58, so the wheels hold on every plane: with the yaw
//   rate converted to the body rate the slope leaves no systematic error, and the cross-track
//   error on a plane stays within 1.5x that on flat ground, or 0.1 mm (issue 16's target);
// - without the conversion the heading turns at cos(phi) / cos(theta) (0.87 to 1.15 on 30 deg)
//   times the command, so the error must be larger than with it;
// - on the side slope gravity pulls sideways with g sin(20 deg) = 3.4 m/s^2 on tyres that hold:
//   the cross-track error stays below 1 cm (a slide would drift centimetres per second);
// - rolling_hills' creases are 12.5 deg steps, finer than paper_ramps' 15 deg ones: the bounds
//   of paper_ramps (test_closed_loop.cpp: 3 cm RMS, 0.1 rad RMS heading) hold, and the loop
//   ends within 5 cm of where it started.
// - the inclination filter (--estimator inclination) estimates the roll to 0.0025-0.0026 rad
//   RMS on the 30 deg arc (metrics roll_rmse_incl), so the conversion factor cos(theta) /
//   cos(phi) it gives is off by tan(30 deg) 0.0026 = 0.15 % at most per angle, against up to
//   15 % with roll 0 (the pitch-only estimators): it must meet the same 1.5x-flat target as the
//   true angles (measured 1.42x lpv, 1.43x linear, 1.08x nonlinear) and beat the Kalman pitch
//   with roll 0 (measured 3.8x, 5.8x, 5.1x larger).
#include <gtest/gtest.h>

#include <algorithm>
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

ClosedLoopOptions options(ControllerKind kind, bool body_rate = true,
                          lt::sim::EstimatorKind estimator = lt::sim::EstimatorKind::truth) {
  ClosedLoopOptions o;
  o.controller = kind;
  o.gains = shipped_gains(kind);
  o.estimator = estimator;
  o.body_rate = body_rate;
  return o;
}

std::vector<TraceRow> trace(const std::string& name, const ClosedLoopOptions& o) {
  return run_rows(shipped_scenario(name), o);
}

lt::sim::Metrics run(const std::string& name, const ClosedLoopOptions& o) {
  return lt::sim::compute_metrics(trace(name, o), lt::sim::MetricsOptions{});
}

// The paths lie on the terrain they are named after, with room on each side, and the
// compensated speed v_r0 / cos(theta) inside the paper's polytope [0.2, 0.5] m/s.
TEST(SlopeScenarios, PathsMeetTheSlopesTheyAreNamedAfter) {
  const double deg = M_PI / 180.0;
  const struct {
    const char* name;
    double max_slope;  // along the path [rad]
  } cases[] = {{"arc_flat", 0.0},
               {"arc_on_plane_20", 20 * deg},
               {"arc_on_plane_30", 30 * deg},
               {"side_slope_20", 0.0},  // across the path only
               {"rolling_hills", 25 * deg}};
  for (const auto& c : cases) {
    const lt::io::PathTerrainReport rep = lt::io::analyse_path_on_terrain(shipped_scenario(c.name));
    EXPECT_NEAR(rep.max_abs_slope, c.max_slope, 1e-3) << c.name;
    EXPECT_GE(rep.min_lateral_support, 0.5) << c.name;
    EXPECT_GE(rep.min_compensated_speed, 0.2) << c.name;
    EXPECT_LE(rep.max_compensated_speed, 0.5) << c.name;
  }
}

class OnSlopes : public ::testing::TestWithParam<ControllerKind> {};

TEST_P(OnSlopes, ArcOnAPlaneTracksAsOnFlatGround) {
  const double flat = run("arc_flat", options(GetParam())).rms_e2;
  for (const char* plane : {"arc_on_plane_20", "arc_on_plane_30"}) {
    const lt::sim::Metrics m = run(plane, options(GetParam()));
    EXPECT_LE(m.rms_e2, std::max(1.5 * flat, 1e-4)) << plane << ", flat " << flat;
    EXPECT_LT(m.max_abs_e2, 0.01) << plane;
  }
}

TEST_P(OnSlopes, TheBodyRateConversionReducesTheErrorOn30Deg) {
  const double with = run("arc_on_plane_30", options(GetParam(), true)).rms_e2;
  const double without = run("arc_on_plane_30", options(GetParam(), false)).rms_e2;
  EXPECT_LT(with, without);
}

TEST_P(OnSlopes, TheEstimatedRollCompletesTheConversionOn30Deg) {
  using lt::sim::EstimatorKind;
  const double flat = run("arc_flat", options(GetParam(), true, EstimatorKind::inclination)).rms_e2;
  const double estimated =
      run("arc_on_plane_30", options(GetParam(), true, EstimatorKind::inclination)).rms_e2;
  const double roll_zero =
      run("arc_on_plane_30", options(GetParam(), true, EstimatorKind::kalman)).rms_e2;
  EXPECT_LE(estimated, std::max(1.5 * flat, 1e-4)) << "flat " << flat;
  EXPECT_LT(estimated, roll_zero);
}

TEST_P(OnSlopes, SideSlopeTraverseHolds) {
  const lt::sim::Metrics m = run("side_slope_20", options(GetParam()));
  EXPECT_LT(m.max_abs_e2, 0.01);
  EXPECT_LT(m.rms_e1, 0.01);
}

TEST_P(OnSlopes, RollingHillsLoopCloses) {
  const std::vector<TraceRow> rows = trace("rolling_hills", options(GetParam()));
  const lt::sim::Metrics m = lt::sim::compute_metrics(rows, lt::sim::MetricsOptions{});
  EXPECT_LT(m.rms_e1, 0.03);
  EXPECT_LT(m.rms_e2, 0.03);
  EXPECT_LT(m.rms_e3, 0.10);
  const TraceRow& last = rows.back();
  EXPECT_LT(std::hypot(last.x - rows.front().x, last.y - rows.front().y), 0.05);
  double theta_max = 0.0;  // it went over the 25 deg flanks
  for (const TraceRow& r : rows) theta_max = std::max(theta_max, std::abs(r.theta_true));
  EXPECT_GT(theta_max, 20.0 * M_PI / 180.0);
}

INSTANTIATE_TEST_SUITE_P(SlopeScenarios, OnSlopes,
                         ::testing::Values(ControllerKind::lpv, ControllerKind::nonlinear,
                                           ControllerKind::linear),
                         [](const auto& info) { return lt::sim::to_string(info.param); });

}  // namespace
