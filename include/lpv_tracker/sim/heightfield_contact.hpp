// The contact of a sphere (a wheel or the caster) with a heightfield's triangles, computed
// exactly: the deepest penetration over the triangles of the cells under the sphere, from the
// closest point of each triangle to the centre (Ericson, Real-Time Collision Detection, 5.1.5).
//
// Why not ODE's heightfield collider for spheres: ODE 0.16's (Debian libode 2:0.16.2) misses
// sphere contacts altogether in thin bands just beside a grid line: on
// rolling_hills_heightfield's grid a 3 cm sphere 0.5 mm deep in the surface at the foot of a
// ridge got no contact over 65 of 357 positions 0.7 mm apart at y = 0.999 (1 mm from a row),
// none at y = 1.0 or 0.99, and the robot's caster fell through there and flipped it
// (tests/sim/test_heightfield.cpp, SphereContactsDoNotMissWhereOdesDo). The plant keeps ODE's
// heightfield geom for the chassis box and the ray probe, and uses this for the spheres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "lpv_tracker/sim/terrain_heightfield.hpp"

namespace lpv_tracker {
namespace sim {

struct SphereContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();     ///< the sphere's deepest point [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< from the surface into the sphere
  double depth = 0.0;                                  ///< penetration [m], > 0
};

/// Closest point of triangle (a, b, c) to p (Ericson's Voronoi-region test).
inline Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c) noexcept {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// The deepest contact of the sphere (centre [m], radius [m]) with the heightfield's surface,
/// or false when it does not touch it. A centre under the surface (sunk deeper than the radius)
/// is pushed out along the normal of the triangle above it. Only the triangles of the cells the
/// sphere's footprint overlaps are tested; off the footprint there is no contact.
inline bool sphere_heightfield_contact(const TerrainHeightfield& h, const Eigen::Vector3d& centre,
                                       double radius, SphereContact& out) noexcept {
  if (h.empty()) return false;
  if (h.contains(centre.x(), centre.y())) {
    const HeightfieldPoint s = h.point_at(centre.x(), centre.y());
    if (centre.z() < s.height) {
      out.normal = Eigen::Vector3d(-s.gradient.x(), -s.gradient.y(), 1.0).normalized();
      out.depth = radius + (s.height - centre.z()) * out.normal.z();
      out.point = centre - radius * out.normal;
      return true;
    }
  }
  const double u0 = (centre.x() - radius - h.origin.x()) / h.cell;
  const double u1 = (centre.x() + radius - h.origin.x()) / h.cell;
  const double v0 = (centre.y() - radius - h.origin.y()) / h.cell;
  const double v1 = (centre.y() + radius - h.origin.y()) / h.cell;
  const double last_c = static_cast<double>(h.cols - 2);
  const double last_r = static_cast<double>(h.rows - 2);
  if (u1 < 0.0 || v1 < 0.0 || u0 > last_c + 1.0 || v0 > last_r + 1.0) return false;
  const auto c0 = static_cast<std::size_t>(std::max(0.0, std::floor(u0)));
  const auto c1 = static_cast<std::size_t>(std::min(last_c, std::floor(u1)));
  const auto r0 = static_cast<std::size_t>(std::max(0.0, std::floor(v0)));
  const auto r1 = static_cast<std::size_t>(std::min(last_r, std::floor(v1)));
  bool found = false;
  for (std::size_t r = r0; r <= r1; ++r) {
    for (std::size_t c = c0; c <= c1; ++c) {
      const Eigen::Vector3d a = h.vertex(c, r);
      const Eigen::Vector3d d = h.vertex(c + 1, r + 1);
      const Eigen::Vector3d tri[2][2] = {{h.vertex(c + 1, r), d}, {d, h.vertex(c, r + 1)}};
      for (const auto& t : tri) {
        const Eigen::Vector3d gap = centre - closest_point_on_triangle(centre, a, t[0], t[1]);
        const double dist = gap.norm();
        const double depth = radius - dist;
        if (depth <= 0.0 || (found && depth <= out.depth)) continue;
        out.normal = dist > 1e-12 ? Eigen::Vector3d(gap / dist)
                                  : Eigen::Vector3d((t[0] - a).cross(t[1] - a).normalized());
        out.depth = depth;
        out.point = centre - radius * out.normal;
        found = true;
      }
    }
  }
  return found;
}

}  // namespace sim
}  // namespace lpv_tracker
