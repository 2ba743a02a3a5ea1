// Heightfield terrain: the closed-form triangles of TerrainHeightfield against ODE's own
// collision surface (a ray cast by Plant::collide_terrain_at), validation, and a tilted plane
// built as a heightfield against the same plane built as a strip (docs/design.md, "Terrain").
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/heightfield_contact.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/sim/terrain.hpp"
#include "sim_test_support.hpp"

namespace lpv_tracker {
namespace sim {
namespace {

using test::deg;
using test::kPi;

/// A 6 x 5 grid of uneven heights (0 to 0.12 m, 0.2 m cells): neighbouring cells differ, so
/// the diagonal ODE splits each cell along decides the height inside it.
TerrainHeightfield bumpy_grid() {
  TerrainHeightfield h;
  h.origin = {0.3, -0.4};
  h.cell = 0.2;
  h.cols = 6;
  h.rows = 5;
  h.max_slope = deg(35);
  for (std::size_t r = 0; r < h.rows; ++r)
    for (std::size_t c = 0; c < h.cols; ++c)
      h.heights.push_back(0.06 + 0.06 * std::sin(1.3 * double(c) + 2.1 * double(r)));
  h.friction = 0.7;
  return h;
}

/// The plane z = (p - o) . dir tan(slope) over [x0, x0 + 4] x [-1, 1] sampled every `cell`,
/// lifted so that its lowest sample is 0, as a heightfield; `dir` = (cos heading, sin heading).
TerrainHeightfield plane_grid(double slope, double heading, double cell = 0.1) {
  TerrainHeightfield h;
  h.origin = {-1.0, -1.0};
  h.cell = cell;
  h.cols = static_cast<std::size_t>(std::lround(4.0 / cell)) + 1;
  h.rows = static_cast<std::size_t>(std::lround(2.0 / cell)) + 1;
  h.max_slope = slope + deg(1);
  double lowest = INFINITY;
  for (std::size_t r = 0; r < h.rows; ++r) {
    for (std::size_t c = 0; c < h.cols; ++c) {
      const double x = h.origin.x() + double(c) * cell;
      const double y = h.origin.y() + double(r) * cell;
      h.heights.push_back((x * std::cos(heading) + y * std::sin(heading)) * std::tan(slope));
      lowest = std::min(lowest, h.heights.back());
    }
  }
  for (double& z : h.heights) z -= lowest;
  return h;
}

TEST(Heightfield, TrianglesMatchOdesCollisionSurface) {
  Terrain t;
  t.heightfield = bumpy_grid();
  const Plant plant(RobotParams{}, t, PlantConfig{}, {-1.0, -1.0, 0.0}, 1);
  const TerrainMap& map = plant.terrain();
  const TerrainHeightfield& h = t.heightfield;
  int above_diagonal = 0;
  int below_diagonal = 0;
  for (double u = 0.013; u < h.size_x(); u += 0.037) {
    for (double v = 0.011; v < h.size_y(); v += 0.041) {
      const double x = h.origin.x() + u;
      const double y = h.origin.y() + v;
      const SurfacePoint ours = map.surface_at(x, y);
      const SurfacePoint ode = plant.collide_terrain_at(x, y);
      ASSERT_EQ(ours.patch, SurfacePoint::kHeightfield);
      ASSERT_EQ(ode.patch, SurfacePoint::kHeightfield) << x << ", " << y;
      EXPECT_NEAR(ours.height, ode.height, 1e-9) << x << ", " << y;
      EXPECT_NEAR((ours.normal - ode.normal).norm(), 0.0, 1e-9) << x << ", " << y;
      EXPECT_DOUBLE_EQ(ode.friction, 0.7);
      const double s = std::fmod(u / h.cell, 1.0);
      const double tt = std::fmod(v / h.cell, 1.0);
      (s >= tt ? below_diagonal : above_diagonal) += 1;
    }
  }
  EXPECT_GT(above_diagonal, 50);  // both triangles of the cells were probed
  EXPECT_GT(below_diagonal, 50);
  // Beside the footprint: the ground plane, with its friction.
  const SurfacePoint ground = plant.collide_terrain_at(h.origin.x() - 0.1, 0.0);
  EXPECT_EQ(ground.patch, -1);
  EXPECT_NEAR(ground.height, 0.0, 1e-12);
}

TEST(Heightfield, TheDrawnTrianglesAreTheCollidedOnes) {
  const TerrainHeightfield h = bumpy_grid();
  const std::vector<Eigen::Vector3d> v = h.triangles();
  ASSERT_EQ(v.size(), 6u * (h.rows - 1) * (h.cols - 1));
  for (std::size_t i = 0; i < v.size(); i += 3) {
    // Each triangle's plane is point_at()'s at its centroid, and it faces up.
    const Eigen::Vector3d centroid = (v[i] + v[i + 1] + v[i + 2]) / 3.0;
    const HeightfieldPoint p = h.point_at(centroid.x(), centroid.y());
    EXPECT_NEAR(p.height, centroid.z(), 1e-12) << i;
    const Eigen::Vector3d n = (v[i + 1] - v[i]).cross(v[i + 2] - v[i]);
    ASSERT_GT(n.z(), 0.0) << i;
    EXPECT_NEAR(-n.x() / n.z(), p.gradient.x(), 1e-9) << i;
    EXPECT_NEAR(-n.y() / n.z(), p.gradient.y(), 1e-9) << i;
  }
  EXPECT_TRUE(TerrainHeightfield{}.triangles().empty());
}

TEST(Heightfield, SphereContactIsTheDeepestPenetration) {
  TerrainHeightfield flat;
  flat.origin = {0.0, 0.0};
  flat.cell = 0.1;
  flat.rows = flat.cols = 3;
  flat.heights.assign(9, 0.1);
  SphereContact c;
  ASSERT_TRUE(sphere_heightfield_contact(flat, {0.13, 0.07, 0.1 + 0.03 - 0.001}, 0.03, c));
  EXPECT_NEAR(c.depth, 0.001, 1e-12);
  EXPECT_NEAR((c.normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((c.point - Eigen::Vector3d(0.13, 0.07, 0.1 - 0.001)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(sphere_heightfield_contact(flat, {0.13, 0.07, 0.1 + 0.0301}, 0.03, c));
  EXPECT_FALSE(sphere_heightfield_contact(flat, {0.5, 0.07, 0.1}, 0.03, c));  // off the grid
  // Sunk below the surface: pushed out upwards, deeper than the radius.
  ASSERT_TRUE(sphere_heightfield_contact(flat, {0.13, 0.07, 0.09}, 0.03, c));
  EXPECT_NEAR(c.depth, 0.04, 1e-12);
  EXPECT_NEAR(c.normal.z(), 1.0, 1e-12);
  // Beside a convex edge (the top at 0.1 m up to x = 0.1, then a 45 deg face down to 0 at
  // x = 0.2), the sphere over the top face: the contact is the top face's, depth 1 mm.
  TerrainHeightfield step = flat;
  for (std::size_t r = 0; r < 3; ++r) step.heights[r * 3 + 2] = 0.0;
  step.max_slope = deg(50);
  ASSERT_TRUE(sphere_heightfield_contact(step, {0.099, 0.05, 0.1 + 0.029}, 0.03, c));
  EXPECT_NEAR(c.depth, 0.001, 1e-9);
  EXPECT_NEAR(c.normal.z(), 1.0, 1e-9);
  // Past the edge, over the 45 deg face: the contact is the edge (the corner), the normal from
  // the edge to the centre.
  ASSERT_TRUE(sphere_heightfield_contact(step, {0.11, 0.05, 0.1 + 0.02}, 0.03, c));
  EXPECT_NEAR(c.depth, 0.03 - std::hypot(0.01, 0.02), 1e-9);
  EXPECT_NEAR(c.normal.x(), 0.01 / std::hypot(0.01, 0.02), 1e-9);
}

TEST(Heightfield, SphereContactsDoNotMissBesideGridLines) {
  // Where ODE 0.16's sphere collider finds nothing (heightfield_contact.hpp): a 3 cm sphere
  // 0.5 mm deep at the foot of rolling_hills_heightfield's first ridge, 1 mm beside a grid row.
  const io::Scenario sc = io::load_scenario_file(std::string(LPV_TRACKER_SOURCE_DIR) +
                                                 "/config/scenarios/rolling_hills_heightfield.yaml");
  const TerrainMap map(sc.terrain);
  for (const double r : {0.03, 0.075}) {
    for (double x = 3.75; x > 3.5; x -= 0.0007) {
      const double y = 0.999;
      const SurfacePoint s = map.surface_at(x, y);
      const Eigen::Vector3d centre(x, y, s.height + r / s.normal.z() - 0.0005);
      SphereContact c;
      ASSERT_TRUE(sphere_heightfield_contact(sc.terrain.heightfield, centre, r, c)) << x;
      // 0.5 mm vertically is 0.5 cos(slope) mm along the normal from the triangle under the
      // centre; a neighbouring triangle at a concave crease may be deeper, by up to 0.4 mm
      // for the caster here (1.1 mm for the wheel).
      EXPECT_GT(c.depth, 0.0004) << x;
      EXPECT_LT(c.depth, r == 0.03 ? 0.001 : 0.0017) << x;
    }
  }
  // The robot of the closed loop that flipped there: driving -x at y = 0.9995 over the ridge,
  // its pitch stays that of the ground (the ridge's 25 deg at most; 38 deg and a flip before).
  Plant plant(sc.robot, sc.terrain, sc.plant_config(), {4.3, 0.9995, kPi}, 1);
  const double w = 0.4 / sc.robot.wheel_radius;
  plant.set_wheel_speed_targets(w, w);
  double max_pitch = 0.0;
  for (int k = 0; k < 250; ++k) {
    plant.step(0.01);
    max_pitch = std::max(max_pitch, std::abs(plant.state().pitch));
  }
  EXPECT_GT(max_pitch, deg(20));
  EXPECT_LT(max_pitch, deg(25));
  EXPECT_GT(plant.state().position.z(), 0.05);  // it went up the ridge (0.256 m high)
}

TEST(Heightfield, StripBoxesMatchOdesCollisionSurfaceToo) {
  Terrain t = test::paper_climb();
  const Plant plant(RobotParams{}, t, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  for (double x = 0.05; x < 5.0; x += 0.09) {
    const SurfacePoint ours = plant.terrain().surface_at(x, 0.1);
    const SurfacePoint ode = plant.collide_terrain_at(x, 0.1);
    EXPECT_NEAR(ours.height, ode.height, 1e-9) << x;
    EXPECT_EQ(ours.patch, ode.patch) << x;
  }
}

TEST(Heightfield, ValidationNamesTheField) {
  const auto error = [](const TerrainHeightfield& h) {
    try {
      h.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  TerrainHeightfield h = bumpy_grid();
  EXPECT_EQ(error(h), "no error");
  h.heights.pop_back();
  EXPECT_NE(error(h).find("heightfield.heights: holds 29 values, not rows * cols = 30"),
            std::string::npos);
  h = bumpy_grid();
  h.heights[7] = NAN;
  EXPECT_NE(error(h).find("heightfield.heights: row 1, column 1: must be finite and >= 0"),
            std::string::npos);
  h.heights[7] = -0.01;
  EXPECT_NE(error(h).find("row 1, column 1"), std::string::npos);
  h = bumpy_grid();
  ASSERT_GT(h.steepest_slope(), deg(25));
  h.max_slope = deg(20);
  EXPECT_NE(error(h).find("heightfield.heights: a triangle is inclined "), std::string::npos);
  EXPECT_NE(error(h).find("more than the stated max_slope 20.0"), std::string::npos) << error(h);
  h.max_slope = deg(60);
  EXPECT_NE(error(h).find("heightfield.max_slope"), std::string::npos);
  h = bumpy_grid();
  h.cell = 0.0;
  EXPECT_NE(error(h).find("heightfield.cell"), std::string::npos);
  h = bumpy_grid();
  h.rows = 1;
  h.heights.resize(6);
  EXPECT_NE(error(h).find("at least 2 rows"), std::string::npos);
}

/// The robot standing still on `t` at heading `psi` for 1 s, then driving 0.3 m/s for 2 s:
/// pitch, roll and base_link's height above the surface under it at both times.
struct Pose3 {
  double pitch, roll, clearance, yaw;
};
std::pair<Pose3, Pose3> stand_and_drive(const Terrain& t, double psi) {
  const RobotParams robot;
  Plant plant(robot, t, PlantConfig{}, {0.0, 0.0, psi}, 3);
  plant.step(1.0);
  const PlantState a = plant.state();
  const double za = plant.terrain().surface_at(a.position.x(), a.position.y()).height;
  const double w = 0.3 / robot.wheel_radius;
  plant.set_wheel_speed_targets(w, w);
  plant.step(2.0);
  const PlantState b = plant.state();
  const double zb = plant.terrain().surface_at(b.position.x(), b.position.y()).height;
  EXPECT_GT((b.position - a.position).norm(), 0.5);
  return {{a.pitch, a.roll, a.position.z() - za, a.yaw},
          {b.pitch, b.roll, b.position.z() - zb, b.yaw}};
}

TEST(Heightfield, ATiltedPlaneGivesTheStripPlanesPitchAndRoll) {
  // 20 deg, rising along a heading of 30 deg; the robot faces 30 deg (pure pitch) and 75 deg
  // (pitch and roll). The strip starts at (-1, 0) - 1.2 dir, so it covers the whole drive.
  const double slope = deg(20);
  const double heading = deg(30);
  const Eigen::Vector2d dir(std::cos(heading), std::sin(heading));
  for (const double psi : {deg(30), deg(75)}) {
    Terrain strip;
    TerrainStrip s;
    s.heading = heading;
    s.width = 6.0;
    const Eigen::Vector2d start = -1.5 * dir;
    s.start = {start.x(), start.y(), 0.0};
    s.sections = {{4.0, slope, 1.0}};
    strip.strips.push_back(s);
    Terrain field;
    field.heightfield = plane_grid(slope, heading);
    const auto [sa, sb] = stand_and_drive(strip, psi);
    const auto [ha, hb] = stand_and_drive(field, psi);
    // On the plane: tan(pitch) = tan(slope) cos(yaw - heading), with the yaw reached (across
    // the slope the frictionless caster lets the robot turn downhill). At rest both agree to
    // 0.01 deg; driving (the contacts' compliance rocks the chassis) to the 0.05 deg of the
    // closed form.
    EXPECT_NEAR(ha.yaw, sa.yaw, deg(0.01)) << "psi " << psi;
    const double pitch = std::atan(std::tan(slope) * std::cos(sa.yaw - heading));
    EXPECT_NEAR(sa.pitch, pitch, deg(0.05));
    EXPECT_NEAR(ha.pitch, sa.pitch, deg(0.01)) << "psi " << psi;
    EXPECT_NEAR(ha.roll, sa.roll, deg(0.01)) << "psi " << psi;
    EXPECT_NEAR(hb.pitch, sb.pitch, deg(0.05)) << "psi " << psi;
    EXPECT_NEAR(hb.roll, sb.roll, deg(0.05)) << "psi " << psi;
    // base_link sits on the surface (the wheels' contact compression, well under 1 mm).
    EXPECT_NEAR(ha.clearance, sa.clearance, 1e-4);
    EXPECT_NEAR(hb.clearance, sb.clearance, 1e-4);
    EXPECT_LT(std::abs(ha.clearance), 1e-3);
  }
}

}  // namespace
}  // namespace sim
}  // namespace lpv_tracker
