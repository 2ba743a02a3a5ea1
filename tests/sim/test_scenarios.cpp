// The shipped scenarios are physically consistent: the ramps lie under the straight segments,
// the compensated feedforward speed stays inside the LPV polytope, corners are on flat ground,
// the surface is continuous along the path and there is room on each side of the path.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/sim/terrain.hpp"
#include "sim_test_support.hpp"

namespace lpv_tracker {
namespace {

using sim::test::deg;

io::Scenario shipped(const std::string& name) {
  return io::load_scenario_file(std::string(LPV_TRACKER_SOURCE_DIR) + "/config/scenarios/" + name +
                                ".yaml");
}

struct PathProfile {
  double min_slope = 0.0, max_slope = 0.0;  // signed, along the path [rad]
  double max_v_r0_on_30 = 0.0;              // [m/s]
  double max_height_step = 0.0;             // between consecutive samples, minus the slope part [m]
};

PathProfile profile(const io::Scenario& sc) {
  const ReferenceTrajectory<double> ref(sc.reference);
  const sim::TerrainMap map(sc.terrain);
  PathProfile p;
  double z_prev = NAN, x_prev = 0, y_prev = 0;
  for (double t = 0.0; t < ref.duration(); t += 0.01) {
    const ReferenceSample<double> r = ref.evaluate(t);
    const sim::SurfacePoint s = map.surface_at(r.x, r.y);
    const double slope = s.slope_along(r.psi);
    p.min_slope = std::min(p.min_slope, slope);
    p.max_slope = std::max(p.max_slope, slope);
    if (std::abs(std::abs(slope) - deg(30)) < 1e-6)
      p.max_v_r0_on_30 = std::max(p.max_v_r0_on_30, r.v_r0);
    if (std::isfinite(z_prev)) {
      const double ds = std::hypot(r.x - x_prev, r.y - y_prev);
      p.max_height_step =
          std::max(p.max_height_step, std::abs(s.height - z_prev) - ds * std::tan(deg(30)));
    }
    z_prev = s.height;
    x_prev = r.x;
    y_prev = r.y;
  }
  return p;
}

void expect_consistent(const io::Scenario& sc) {
  const io::PathTerrainReport rep = io::analyse_path_on_terrain(sc);
  EXPECT_GE(rep.min_compensated_speed, 0.2) << sc.name;  // the paper's polytope [0.2, 0.5]
  EXPECT_LE(rep.max_compensated_speed, 0.5) << sc.name;
  EXPECT_LT(rep.max_abs_slope_on_arcs, 1e-9) << sc.name;  // corners on flat ground
  EXPECT_GE(rep.min_lateral_support, 0.5) << sc.name << " at t = " << rep.time_at_min_support;
  const PathProfile p = profile(sc);
  EXPECT_LT(p.max_height_step, 1e-3) << sc.name;  // no step in the surface along the path
  const ReferenceTrajectory<double> ref(sc.reference);
  EXPECT_GE(sc.duration, ref.duration()) << sc.name;
  EXPECT_LE(sc.duration, ref.duration() + 3.0) << sc.name;
  for (const auto& d : sc.disturbances) {
    // Pushes happen on a straight, flat stretch (not on a ramp: it could push the robot off).
    const ReferenceSample<double> r = ref.evaluate(d.time);
    EXPECT_EQ(sc.reference.segments[r.segment].kind, SegmentKind::line) << sc.name;
    EXPECT_NEAR(sim::TerrainMap(sc.terrain).surface_at(r.x, r.y).slope_along(r.psi), 0.0, 1e-9);
  }
}

TEST(ShippedScenarios, PaperRampsIsTheFirstExperiment) {
  const io::Scenario sc = shipped("paper_ramps");
  expect_consistent(sc);
  int lines = 0;
  for (const auto& s : sc.reference.segments) lines += s.kind == SegmentKind::line ? 1 : 0;
  EXPECT_EQ(lines, 4);
  const PathProfile p = profile(sc);
  EXPECT_NEAR(p.max_slope, deg(30), 1e-9);   // climbs +pi/6
  EXPECT_NEAR(p.min_slope, -deg(30), 1e-9);  // descends -pi/6
  EXPECT_LE(p.max_v_r0_on_30, 0.433);        // 0.433 / cos30 = 0.5
  bool speed_changes = false;
  for (std::size_t i = 1; i < sc.reference.segments.size(); ++i)
    speed_changes |= sc.reference.segments[i].v_r0 != sc.reference.segments[i - 1].v_r0;
  EXPECT_TRUE(speed_changes);
  EXPECT_EQ(sc.disturbances.size(), 1u);
  EXPECT_LE(sc.duration, 80.0);
}

TEST(ShippedScenarios, PaperCurveIsTheSecondExperiment) {
  const io::Scenario sc = shipped("paper_curve");
  expect_consistent(sc);
  ASSERT_EQ(sc.reference.segments.size(), 3u);
  EXPECT_EQ(sc.reference.segments[0].kind, SegmentKind::line);
  EXPECT_EQ(sc.reference.segments[1].kind, SegmentKind::arc);
  EXPECT_EQ(sc.reference.segments[2].kind, SegmentKind::line);
  const PathProfile p = profile(sc);
  EXPECT_GT(p.max_slope, deg(5));  // tilt variations
  EXPECT_LT(p.min_slope, -deg(5));
  EXPECT_LE(sc.duration, 80.0);
}

TEST(ShippedScenarios, ShortTestIsShort) {
  const io::Scenario sc = shipped("short_test");
  expect_consistent(sc);
  EXPECT_LE(sc.duration, 15.0);
  EXPECT_GT(std::abs(sc.initial_offset.y), 0.0);
}

TEST(ShippedScenarios, AnalysisFlagsARobotDrivingOffAnEdge) {
  io::Scenario sc = shipped("paper_ramps");
  sc.terrain.strips[1].width = 0.9;  // plateau now ends 0.35 m right of line 1's end
  sc.terrain.strips[1].start.y() = 0.45 - 0.1;
  const io::PathTerrainReport rep = io::analyse_path_on_terrain(sc);
  EXPECT_LT(rep.min_lateral_support, 0.5);
}

}  // namespace
}  // namespace lpv_tracker
