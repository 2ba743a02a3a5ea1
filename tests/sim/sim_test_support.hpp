// Shared helpers of the sim tests: terrains and a settled robot.
#pragma once

#include <cmath>

#include "lpv_tracker/sim/plant.hpp"

namespace lpv_tracker {
namespace sim {
namespace test {

constexpr double kPi = 3.14159265358979323846;
inline double deg(double d) {
  return d * kPi / 180.0;
}

/// One strip along +x starting at x = x0 with the given sections.
inline Terrain strip_terrain(double x0, std::vector<TerrainSection> sections, double width = 1.2) {
  Terrain t;
  TerrainStrip s;
  s.start = {x0, 0.0, 0.0};
  s.width = width;
  s.sections = std::move(sections);
  t.strips.push_back(s);
  return t;
}

/// A long uniform slope along +x covering x in [-1, 3] (the robot stands on it at x = 0.5).
inline Terrain plane_slope(double slope, double friction = 1.0) {
  Terrain t = strip_terrain(-1.0, {{4.0, slope, friction}}, 2.0);
  // The strip starts at z = 0 and rises; a descending plane starts high instead.
  if (slope < 0.0) t.strips[0].start.z() = 4.0 * std::tan(-slope);
  return t;
}

/// The paper ramp: flat run-up of 1 m, 15/30/15 deg sections of 0.4/1.0/0.4 m, plateau.
inline Terrain paper_climb(double plateau = 2.0) {
  return strip_terrain(
      1.0, {{0.4, deg(15), 1.0}, {1.0, deg(30), 1.0}, {0.4, deg(15), 1.0}, {plateau, 0.0, 1.0}});
}

/// Height of the paper_climb plateau [m].
inline double paper_climb_height() {
  return 0.8 * std::tan(deg(15)) + std::tan(deg(30));
}

}  // namespace test
}  // namespace sim
}  // namespace lpv_tracker
