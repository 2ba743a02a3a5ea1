// Terrain description (filled from a scenario file) and its exact geometry: flat ground at
// z = 0 plus strips of chained sections, each section a ramp (slope != 0) or a plateau
// (slope = 0) with its own friction coefficient, and optionally one heightfield
// (terrain_heightfield.hpp) replacing the ground over its footprint. Plain data + closed-form
// queries, Eigen + std.
//
// A strip starts at `start` (the centre of its entry edge, world [m]) and runs along `heading`;
// each section continues where the previous one ended, so the surface is continuous along the
// strip. Section `length` is the horizontal run [m]; the section rises length * tan(slope).
// The plant builds each section as a box whose top face is the section surface and whose body
// reaches below the ground plane (no overhangs).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lpv_tracker/sim/terrain_heightfield.hpp"

namespace lpv_tracker {
namespace sim {

struct TerrainSection {
  double length = 1.0;    ///< horizontal run [m], > 0
  double slope = 0.0;     ///< inclination along the strip heading [rad], + = rising; |.| < 60 deg
  double friction = 1.0;  ///< Coulomb coefficient of the surface [-]
};

struct TerrainStrip {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< centre of the entry edge, world [m]
  double heading = 0.0;                             ///< direction of the strip [rad] (ENU yaw)
  double width = 1.0;                               ///< [m]
  std::vector<TerrainSection> sections;             ///< at least one
};

struct Terrain {
  double ground_friction = 1.0;  ///< Coulomb coefficient of the ground plane z = 0 [-]
  std::vector<TerrainStrip> strips;
  TerrainHeightfield heightfield;  ///< empty() = none

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto bad = [](const std::string& field, const std::string& why) {
      throw std::invalid_argument("Terrain." + field + ": " + why);
    };
    const double max_slope = 60.0 * 3.14159265358979323846 / 180.0;
    if (!std::isfinite(ground_friction) || ground_friction < 0.0)
      bad("ground_friction", "must be finite and >= 0");
    for (std::size_t i = 0; i < strips.size(); ++i) {
      const TerrainStrip& s = strips[i];
      const std::string f = "strips[" + std::to_string(i) + "]";
      if (!s.start.allFinite()) bad(f + ".start", "must be finite [m]");
      if (!std::isfinite(s.heading)) bad(f + ".heading", "must be finite [rad]");
      if (!std::isfinite(s.width) || s.width <= 0.0)
        bad(f + ".width", "must be finite and > 0 [m]");
      if (s.sections.empty()) bad(f + ".sections", "must hold at least one section");
      double z = s.start.z();
      if (z < -1e-6) bad(f + ".start", "z must be >= 0 (the ground plane is z = 0)");
      for (std::size_t k = 0; k < s.sections.size(); ++k) {
        const TerrainSection& c = s.sections[k];
        const std::string g = f + ".sections[" + std::to_string(k) + "]";
        if (!std::isfinite(c.length) || c.length <= 0.0)
          bad(g + ".length", "must be finite and > 0 [m]");
        if (!std::isfinite(c.slope) || std::abs(c.slope) >= max_slope)
          bad(g + ".slope", "must be finite with |slope| < 60 deg");
        if (!std::isfinite(c.friction) || c.friction < 0.0)
          bad(g + ".friction", "must be finite and >= 0");
        z += c.length * std::tan(c.slope);
        if (z < -1e-6) bad(g, "the surface goes below the ground plane z = 0 (by more than 1 um)");
      }
    }
    heightfield.validate("Terrain.heightfield");
  }
};

/// One section placed in the world (derived from a Terrain by TerrainMap).
struct TerrainPatch {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< centre of the entry edge (x, y) [m]
  double z0 = 0.0;                                   ///< surface height at the entry edge [m]
  double heading = 0.0;                              ///< [rad]
  double length = 1.0;                               ///< horizontal run [m]
  double width = 1.0;                                ///< [m]
  double slope = 0.0;                                ///< [rad]
  double friction = 1.0;                             ///< [-]
  std::size_t strip = 0;                             ///< index of the strip
  std::size_t section = 0;                           ///< index of the section in the strip

  Eigen::Vector2d direction() const noexcept { return {std::cos(heading), std::sin(heading)}; }
  Eigen::Vector2d lateral() const noexcept { return {-std::sin(heading), std::cos(heading)}; }
  double z1() const noexcept { return z0 + length * std::tan(slope); }  ///< exit height [m]

  /// Along-strip and lateral coordinates of (x, y) relative to the entry edge centre [m].
  Eigen::Vector2d local(const Eigen::Vector2d& p) const noexcept {
    const Eigen::Vector2d d = p - origin;
    return {d.dot(direction()), d.dot(lateral())};
  }
  bool contains(const Eigen::Vector2d& p) const noexcept {
    const Eigen::Vector2d l = local(p);
    return l.x() >= 0.0 && l.x() <= length && std::abs(l.y()) <= 0.5 * width;
  }
  /// Surface height [m] at along-strip coordinate s [m].
  double height_at(double s) const noexcept { return z0 + s * std::tan(slope); }
  /// Upward unit normal of the surface (world).
  Eigen::Vector3d normal() const noexcept {
    const Eigen::Vector2d d = direction();
    return {-std::sin(slope) * d.x(), -std::sin(slope) * d.y(), std::cos(slope)};
  }
  /// Height gradient (dz/dx, dz/dy) [-].
  Eigen::Vector2d gradient() const noexcept { return std::tan(slope) * direction(); }
};

/// The surface at one (x, y): the highest patch there, or the ground plane.
struct SurfacePoint {
  double height = 0.0;                                 ///< [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< upward unit normal
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  ///< (dz/dx, dz/dy) [-]
  double friction = 1.0;                               ///< [-]
  int patch = -1;  ///< index into TerrainMap::patches(), -1 = ground, kHeightfield
  static constexpr int kHeightfield = -2;  ///< `patch` of a point on the heightfield

  /// Inclination [rad] met by a robot heading psi [rad] here (+ = climbing).
  double slope_along(double psi) const noexcept {
    return std::atan(gradient.x() * std::cos(psi) + gradient.y() * std::sin(psi));
  }
};

/// Closed-form queries on a validated Terrain.
class TerrainMap {
 public:
  explicit TerrainMap(Terrain terrain) : terrain_(std::move(terrain)) {
    terrain_.validate();
    for (std::size_t i = 0; i < terrain_.strips.size(); ++i) {
      const TerrainStrip& s = terrain_.strips[i];
      Eigen::Vector2d o = s.start.head<2>();
      double z = s.start.z();
      const Eigen::Vector2d dir(std::cos(s.heading), std::sin(s.heading));
      for (std::size_t k = 0; k < s.sections.size(); ++k) {
        const TerrainSection& c = s.sections[k];
        TerrainPatch p;
        p.origin = o;
        p.z0 = z;
        p.heading = s.heading;
        p.length = c.length;
        p.width = s.width;
        p.slope = c.slope;
        p.friction = c.friction;
        p.strip = i;
        p.section = k;
        patches_.push_back(p);
        o += c.length * dir;
        z = p.z1();
      }
    }
  }

  const Terrain& terrain() const noexcept { return terrain_; }
  const std::vector<TerrainPatch>& patches() const noexcept { return patches_; }

  /// Surface under (x, y) [m]: the highest patch or heightfield containing the point, else the
  /// ground.
  SurfacePoint surface_at(double x, double y) const noexcept {
    SurfacePoint out;
    out.friction = terrain_.ground_friction;
    const TerrainHeightfield& hf = terrain_.heightfield;
    if (hf.contains(x, y)) {  // replaces the ground plane here
      const HeightfieldPoint q = hf.point_at(x, y);
      out.height = q.height;
      out.gradient = q.gradient;
      out.normal = Eigen::Vector3d(-q.gradient.x(), -q.gradient.y(), 1.0).normalized();
      out.friction = hf.friction;
      out.patch = SurfacePoint::kHeightfield;
    }
    const Eigen::Vector2d p(x, y);
    for (std::size_t i = 0; i < patches_.size(); ++i) {
      const TerrainPatch& q = patches_[i];
      if (!q.contains(p)) continue;
      const double h = q.height_at(q.local(p).x());
      if (out.patch != -1 ? h <= out.height : h < out.height - 1e-12) continue;
      out.height = h;
      out.normal = q.normal();
      out.gradient = q.gradient();
      out.friction = q.friction;
      out.patch = static_cast<int>(i);
    }
    return out;
  }

 private:
  Terrain terrain_;
  std::vector<TerrainPatch> patches_;
};

}  // namespace sim
}  // namespace lpv_tracker
