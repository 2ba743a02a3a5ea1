// The scenario's heightfield as one rviz TRIANGLE_LIST marker (the plant node's latched
// terrain_heightfield topic): the triangles the plant collides (TerrainHeightfield::triangles),
// coloured by inclination as terrain_markers.py colours the strips (level grey, slopes sand,
// darker when steeper), translucent.
#pragma once

#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lpv_tracker/sim/terrain_heightfield.hpp"

namespace lpv_tracker {
namespace ros_layer {

/// Empty when the terrain has no heightfield.
inline visualization_msgs::MarkerArray heightfield_markers(const sim::TerrainHeightfield& h,
                                                           const std::string& frame_id) {
  visualization_msgs::MarkerArray out;
  if (h.empty()) return out;
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.ns = "heightfield";
  m.id = 0;
  m.type = visualization_msgs::Marker::TRIANGLE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color.a = 0.6f;
  const std::vector<Eigen::Vector3d> v = h.triangles();
  m.points.reserve(v.size());
  m.colors.reserve(v.size());
  const double kSixty = 60.0 * M_PI / 180.0;
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) {
    const Eigen::Vector3d n = (v[i + 1] - v[i]).cross(v[i + 2] - v[i]).normalized();
    const double slope = std::acos(std::min(1.0, std::abs(n.z())));  // [rad]
    std_msgs::ColorRGBA c;
    c.a = 0.6f;
    if (slope < 1e-6) {
      c.r = 0.62f, c.g = 0.64f, c.b = 0.68f;
    } else {
      const double k = std::min(slope / kSixty, 1.0);
      c.r = static_cast<float>(0.85 - 0.35 * k);
      c.g = static_cast<float>(0.70 - 0.35 * k);
      c.b = static_cast<float>(0.40 - 0.25 * k);
    }
    for (std::size_t j = 0; j < 3; ++j) {
      geometry_msgs::Point p;
      p.x = v[i + j].x();
      p.y = v[i + j].y();
      p.z = v[i + j].z();
      m.points.push_back(p);
      m.colors.push_back(c);
    }
  }
  out.markers.push_back(m);
  return out;
}

}  // namespace ros_layer
}  // namespace lpv_tracker
