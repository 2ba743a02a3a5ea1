// The heightfield scenarios (issue 16 part 3) in closed loop, for every controller, with the
// body-rate conversion and the true pitch and roll (as test_slope_scenarios.cpp).
//
// Bounds, from the physics rather than from the runs:
// - rolling_hills_heightfield's ridges are smooth (raised cosines, no crease; the steepest
//   triangle 24.97 deg, the crest and foot radii 0.6 m and more, above the 0.33 m wheelbase)
//   and friction 1.0 exceeds tan(25 deg) = 0.47, so the wheels hold: the bounds of the strip
//   version rolling_hills (3 cm RMS e1/e2, 0.1 rad RMS heading, the loop closing within 5 cm)
//   hold; the path meets the ridges at their 24.1 deg along-path slope (the robot's pitch
//   exceeds 20 deg) and at up to 7.6 deg of roll across them (so more than 5 deg, and under
//   10 deg). The chassis rests on three contacts (the wheels 0.17 m either side, the caster
//   0.33 m ahead), which stand at different heights of an oblique ridge: each chord from the
//   caster to a wheel (27.3 deg off the heading) climbs at most tan(25 deg), so the chassis
//   pitches by at most atan(tan(25 deg) / cos(27.3 deg)) = 27.7 deg (28 with the contacts'
//   compliance), more than the path's slope;
// - heightfield_test's bump is 5 cm high and 11.3 deg steep: the chassis (caster to axle
//   0.33 m, over 0.1 m cells) pitches by less than the steepest triangle plus 1 deg and, the
//   bump being seen, by more than half of it; the robot ends on the reference within 1-2 cm.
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

constexpr double kDeg = M_PI / 180.0;

ClosedLoopOptions options(ControllerKind kind) {
  ClosedLoopOptions o;
  o.controller = kind;
  o.gains = shipped_gains(kind);
  o.estimator = lt::sim::EstimatorKind::truth;
  o.body_rate = true;
  return o;
}

std::vector<TraceRow> trace(const std::string& name, const ClosedLoopOptions& o) {
  return run_rows(shipped_scenario(name), o);
}

double max_abs(const std::vector<TraceRow>& rows, double TraceRow::*field) {
  double m = 0.0;
  for (const TraceRow& r : rows) m = std::max(m, std::abs(r.*field));
  return m;
}

TEST(HeightfieldScenarios, TheHillsPathMeetsItsStatedSlopes) {
  const lt::io::PathTerrainReport rep =
      lt::io::analyse_path_on_terrain(shipped_scenario("rolling_hills_heightfield"));
  // The ridges' 24.07 deg along the path, as the triangles sample it: their gradient differs
  // from the raised cosine's by up to cell * max|h''| / 2 = 0.05 * 1.56 / 2 = 0.039 (1.9 deg
  // at 24 deg), and none exceeds the stated 25 deg.
  EXPECT_GT(rep.max_abs_slope, 22.1 * kDeg);
  EXPECT_LE(rep.max_abs_slope, 25.0 * kDeg);
  EXPECT_EQ(rep.max_abs_slope_on_arcs, 0.0);  // the half circles are on flat ground
  EXPECT_GE(rep.min_compensated_speed, 0.2);
  EXPECT_LE(rep.max_compensated_speed, 0.5);
}

class OnHeightfield : public ::testing::TestWithParam<ControllerKind> {};

TEST_P(OnHeightfield, RollingHillsLoopCloses) {
  const std::vector<TraceRow> rows = trace("rolling_hills_heightfield", options(GetParam()));
  const lt::sim::Metrics m = lt::sim::compute_metrics(rows, lt::sim::MetricsOptions{});
  EXPECT_LT(m.rms_e1, 0.03);
  EXPECT_LT(m.rms_e2, 0.03);
  EXPECT_LT(m.rms_e3, 0.10);
  const TraceRow& last = rows.back();
  EXPECT_LT(std::hypot(last.x - rows.front().x, last.y - rows.front().y), 0.05);
  EXPECT_GT(max_abs(rows, &TraceRow::theta_true), 20.0 * kDeg);  // over the 25 deg ridge
  EXPECT_LT(max_abs(rows, &TraceRow::theta_true), 28.0 * kDeg);
  EXPECT_GT(max_abs(rows, &TraceRow::roll_true), 5.0 * kDeg);  // across the oblique ridges
  EXPECT_LT(max_abs(rows, &TraceRow::roll_true), 10.0 * kDeg);
  EXPECT_GT(max_abs(rows, &TraceRow::z), 0.2);  // on top of the 0.256 m ridge
}

TEST_P(OnHeightfield, TheTestBumpIsDrivenOver) {
  const std::vector<TraceRow> rows = trace("heightfield_test", options(GetParam()));
  EXPECT_GT(max_abs(rows, &TraceRow::theta_true), 5.7 * kDeg);
  EXPECT_LT(max_abs(rows, &TraceRow::theta_true), 12.3 * kDeg);
  EXPECT_GT(max_abs(rows, &TraceRow::z), 0.04);
  EXPECT_LT(std::abs(rows.back().e2), 0.01);
  EXPECT_LT(std::abs(rows.back().e1), 0.02);
}

INSTANTIATE_TEST_SUITE_P(HeightfieldScenarios, OnHeightfield,
                         ::testing::Values(ControllerKind::lpv, ControllerKind::nonlinear,
                                           ControllerKind::linear),
                         [](const auto& info) { return lt::sim::to_string(info.param); });

}  // namespace
