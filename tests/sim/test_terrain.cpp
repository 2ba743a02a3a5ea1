// Terrain: closed-form surface queries, validation, and agreement of the ODE boxes with them.
#include <gtest/gtest.h>

#include <cmath>

#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/sim/terrain.hpp"
#include "sim_test_support.hpp"

namespace lpv_tracker {
namespace sim {
namespace {

using test::deg;

Terrain rotated_strip() {
  Terrain t;
  TerrainStrip s;
  s.start = {1.0, 2.0, 0.1};
  s.heading = deg(60);
  s.width = 0.8;
  s.sections = {{0.5, deg(20), 0.9}, {0.7, 0.0, 0.3}, {0.4, -deg(10), 0.5}};
  t.strips.push_back(s);
  return t;
}

TEST(Terrain, SurfaceIsContinuousAlongAStrip) {
  const TerrainMap map(rotated_strip());
  ASSERT_EQ(map.patches().size(), 3u);
  const Eigen::Vector2d dir(std::cos(deg(60)), std::sin(deg(60)));
  const Eigen::Vector2d o(1.0, 2.0);
  auto h = [&](double s) {
    const Eigen::Vector2d p = o + s * dir;
    return map.surface_at(p.x(), p.y());
  };
  const double z1 = 0.1 + 0.5 * std::tan(deg(20));
  EXPECT_NEAR(h(0.25).height, 0.1 + 0.25 * std::tan(deg(20)), 1e-12);
  EXPECT_NEAR(h(0.5 - 1e-9).height, z1, 1e-8);
  EXPECT_NEAR(h(0.5 + 1e-9).height, z1, 1e-8);
  EXPECT_NEAR(h(1.0).height, z1, 1e-12);
  EXPECT_NEAR(h(1.4).height, z1 - 0.2 * std::tan(deg(10)), 1e-12);
  EXPECT_EQ(h(0.25).patch, 0);
  EXPECT_EQ(h(1.0).patch, 1);
  EXPECT_DOUBLE_EQ(h(1.0).friction, 0.3);
  EXPECT_DOUBLE_EQ(h(1.4).friction, 0.5);
  // Slope met by a robot heading along / against / across the strip.
  EXPECT_NEAR(h(0.25).slope_along(deg(60)), deg(20), 1e-12);
  EXPECT_NEAR(h(0.25).slope_along(deg(240)), -deg(20), 1e-12);
  EXPECT_NEAR(h(0.25).slope_along(deg(150)), 0.0, 1e-12);
  // Unit normal, perpendicular to the climbing direction.
  const Eigen::Vector3d n = h(0.25).normal;
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  EXPECT_NEAR(n.dot(Eigen::Vector3d(dir.x(), dir.y(), 0.0) * std::cos(deg(20)) +
                    Eigen::Vector3d(0, 0, std::sin(deg(20)))),
              0.0, 1e-12);
  // Outside: the ground plane.
  const Eigen::Vector2d side = o + 0.25 * dir + 0.41 * Eigen::Vector2d(-dir.y(), dir.x());
  EXPECT_EQ(map.surface_at(side.x(), side.y()).patch, -1);
  EXPECT_DOUBLE_EQ(map.surface_at(side.x(), side.y()).height, 0.0);
}

TEST(Terrain, HighestPatchWins) {
  Terrain t = test::strip_terrain(0.0, {{2.0, 0.0, 0.2}}, 2.0);
  TerrainStrip high;
  high.start = {0.5, 0.0, 0.3};
  high.width = 0.5;
  high.sections = {{0.5, 0.0, 0.7}};
  t.strips.push_back(high);
  const TerrainMap map(t);
  EXPECT_DOUBLE_EQ(map.surface_at(0.75, 0.0).height, 0.3);
  EXPECT_DOUBLE_EQ(map.surface_at(0.75, 0.0).friction, 0.7);
  EXPECT_DOUBLE_EQ(map.surface_at(1.5, 0.0).height, 0.0);
  EXPECT_DOUBLE_EQ(map.surface_at(1.5, 0.0).friction, 0.2);  // ground-level patch
}

TEST(Terrain, ValidationNamesTheField) {
  auto expect_field = [](const Terrain& t, const std::string& field) {
    try {
      t.validate();
      FAIL() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("Terrain." + field), std::string::npos) << e.what();
    }
  };
  Terrain t = rotated_strip();
  t.strips[0].sections[1].length = 0.0;
  expect_field(t, "strips[0].sections[1].length");
  t = rotated_strip();
  t.strips[0].sections[0].slope = deg(61);
  expect_field(t, "strips[0].sections[0].slope");
  t = rotated_strip();
  t.strips[0].sections[2].friction = -0.1;
  expect_field(t, "strips[0].sections[2].friction");
  t = rotated_strip();
  t.strips[0].width = NAN;
  expect_field(t, "strips[0].width");
  t = rotated_strip();
  t.strips[0].sections.clear();
  expect_field(t, "strips[0].sections");
  t = test::strip_terrain(0.0, {{1.0, -deg(10), 1.0}});  // starts at z = 0 and goes down
  expect_field(t, "strips[0].sections[0]");
  t = Terrain{};
  t.ground_friction = NAN;
  expect_field(t, "ground_friction");
}

// The robot placed on each kind of patch settles where the closed-form surface says.
TEST(Terrain, OdeBoxesMatchTheClosedFormSurface) {
  const Terrain t = rotated_strip();
  const TerrainMap map(t);
  const Eigen::Vector2d dir(std::cos(deg(60)), std::sin(deg(60)));
  for (const double s_base : {0.05, 0.8}) {  // robot fully on section 0, fully on section 1
    const Eigen::Vector2d p = Eigen::Vector2d(1.0, 2.0) + s_base * dir;
    Plant plant(RobotParams{}, t, PlantConfig{}, {p.x(), p.y(), deg(60)}, 1);
    plant.step(0.5);
    const PlantState& st = plant.state();
    const SurfacePoint sp = map.surface_at(st.position.x(), st.position.y());
    EXPECT_NEAR(st.position.z(), sp.height, 1e-3) << "s = " << s_base;
    EXPECT_NEAR(st.pitch, sp.slope_along(st.yaw), deg(0.1)) << "s = " << s_base;
    EXPECT_NEAR(st.roll, 0.0, deg(0.1));
    EXPECT_LT((st.position.head<2>() - p).norm(), 2e-3);  // holds (mu = 0.9 > needed)
  }
}

}  // namespace
}  // namespace sim
}  // namespace lpv_tracker
