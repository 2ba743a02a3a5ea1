// A heightfield terrain: a regular grid of heights over a rectangle of the ground plane, the
// surface ODE's dGeomHeightfield builds from it (each cell split into two triangles along the
// diagonal from its (col, row) corner to its (col + 1, row + 1) corner). Plain data and
// closed-form queries on exactly those triangles, Eigen + std (docs/design.md, "Terrain").
//
// Grid: `cols` samples along world +x, `rows` along world +y, `cell` [m] apart; sample (c, r)
// is at origin + (c, r) * cell with height heights[r * cols + c] [m]. The footprint is
// [origin.x, origin.x + (cols - 1) cell] x [origin.y, origin.y + (rows - 1) cell]; there the
// heightfield replaces the ground plane z = 0.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace lpv_tracker {
namespace sim {

/// Height and gradient of the heightfield at one point of its footprint.
struct HeightfieldPoint {
  double height = 0.0;                                 ///< [m]
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  ///< (dz/dx, dz/dy) of the triangle [-]
};

struct TerrainHeightfield {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< world (x, y) of sample (0, 0) [m]
  double cell = 0.1;                                 ///< sample spacing along x and y [m], > 0
  std::size_t rows = 0;        ///< samples along +y (0 = no heightfield, else >= 2)
  std::size_t cols = 0;        ///< samples along +x (>= 2)
  std::vector<double> heights;  ///< rows * cols heights, row-major [m], finite and >= 0
  double friction = 1.0;        ///< Coulomb coefficient of the surface [-]
  /// The stated bound on every triangle's inclination [rad], < 60 deg; validate() checks it.
  double max_slope = 30.0 * 3.14159265358979323846 / 180.0;

  bool empty() const noexcept { return rows == 0 && cols == 0; }
  double size_x() const noexcept { return static_cast<double>(cols - 1) * cell; }  ///< [m]
  double size_y() const noexcept { return static_cast<double>(rows - 1) * cell; }  ///< [m]
  double at(std::size_t c, std::size_t r) const noexcept { return heights[r * cols + c]; }

  bool contains(double x, double y) const noexcept {
    if (empty()) return false;
    const double u = x - origin.x();
    const double v = y - origin.y();
    return u >= 0.0 && v >= 0.0 && u <= size_x() && v <= size_y();
  }

  /// The triangle under (x, y) (a point of the footprint; outside, the nearest edge cell's
  /// plane is extended). Cell (c, r) with fractions s (along x) and t (along y) in [0, 1]:
  /// s >= t is the triangle (c, r), (c+1, r), (c+1, r+1), else (c, r), (c, r+1), (c+1, r+1).
  HeightfieldPoint point_at(double x, double y) const noexcept {
    const double u = (x - origin.x()) / cell;
    const double v = (y - origin.y()) / cell;
    const double cf = std::min(std::max(std::floor(u), 0.0), static_cast<double>(cols - 2));
    const double rf = std::min(std::max(std::floor(v), 0.0), static_cast<double>(rows - 2));
    const auto c = static_cast<std::size_t>(cf);
    const auto r = static_cast<std::size_t>(rf);
    const double s = u - cf;
    const double t = v - rf;
    const double h00 = at(c, r);
    double dx = 0.0;  // height change over one cell along x [m]
    double dy = 0.0;  // along y [m]
    if (s >= t) {
      dx = at(c + 1, r) - h00;
      dy = at(c + 1, r + 1) - at(c + 1, r);
    } else {
      dx = at(c + 1, r + 1) - at(c, r + 1);
      dy = at(c, r + 1) - h00;
    }
    HeightfieldPoint p;
    p.height = h00 + s * dx + t * dy;
    p.gradient = Eigen::Vector2d(dx, dy) / cell;
    return p;
  }

  /// World position of sample (c, r) [m].
  Eigen::Vector3d vertex(std::size_t c, std::size_t r) const noexcept {
    return {origin.x() + static_cast<double>(c) * cell, origin.y() + static_cast<double>(r) * cell,
            at(c, r)};
  }

  /// The surface as a triangle list for drawing (an rviz TRIANGLE_LIST): 3 world points [m] per
  /// triangle, counter-clockwise seen from above, two per cell split as point_at() (and ODE).
  std::vector<Eigen::Vector3d> triangles() const {
    std::vector<Eigen::Vector3d> out;
    if (empty()) return out;
    out.reserve(6 * (rows - 1) * (cols - 1));
    for (std::size_t r = 0; r + 1 < rows; ++r) {
      for (std::size_t c = 0; c + 1 < cols; ++c) {
        out.push_back(vertex(c, r));  // s >= t: (c, r), (c+1, r), (c+1, r+1)
        out.push_back(vertex(c + 1, r));
        out.push_back(vertex(c + 1, r + 1));
        out.push_back(vertex(c, r));  // s < t: (c, r), (c+1, r+1), (c, r+1)
        out.push_back(vertex(c + 1, r + 1));
        out.push_back(vertex(c, r + 1));
      }
    }
    return out;
  }

  /// Steepest triangle inclination of the grid [rad].
  double steepest_slope() const noexcept {
    double g2 = 0.0;  // largest squared gradient norm
    for (std::size_t r = 0; r + 1 < rows; ++r) {
      for (std::size_t c = 0; c + 1 < cols; ++c) {
        const double a = at(c + 1, r) - at(c, r);
        const double b = at(c + 1, r + 1) - at(c + 1, r);
        const double d = at(c + 1, r + 1) - at(c, r + 1);
        const double e = at(c, r + 1) - at(c, r);
        g2 = std::max({g2, a * a + b * b, d * d + e * e});
      }
    }
    return std::atan(std::sqrt(g2) / cell);
  }

  /// Throws std::invalid_argument("heightfield.FIELD: reason"); `prefix` is prepended to FIELD.
  void validate(const std::string& prefix = "heightfield") const {
    auto bad = [&prefix](const std::string& field, const std::string& why) {
      throw std::invalid_argument(prefix + "." + field + ": " + why);
    };
    const double kPi = 3.14159265358979323846;
    if (empty()) return;
    if (!origin.allFinite()) bad("origin", "must be finite [m]");
    if (!std::isfinite(cell) || cell <= 0.0) bad("cell", "must be finite and > 0 [m]");
    if (rows < 2 || cols < 2) bad("heights", "needs at least 2 rows and 2 columns");
    if (heights.size() != rows * cols)
      bad("heights", "holds " + std::to_string(heights.size()) + " values, not rows * cols = " +
                         std::to_string(rows * cols));
    for (std::size_t i = 0; i < heights.size(); ++i)
      if (!std::isfinite(heights[i]) || heights[i] < 0.0)
        bad("heights", "row " + std::to_string(i / cols) + ", column " +
                           std::to_string(i % cols) +
                           ": must be finite and >= 0 [m] (the ground plane is z = 0)");
    if (!std::isfinite(friction) || friction < 0.0) bad("friction", "must be finite and >= 0");
    if (!std::isfinite(max_slope) || max_slope <= 0.0 || max_slope >= kPi / 3.0)
      bad("max_slope", "must be in (0, 60) deg");
    const double steepest = steepest_slope();
    if (steepest > max_slope + 1e-9)
      bad("heights", "a triangle is inclined " + std::to_string(steepest * 180.0 / kPi) +
                         " deg, more than the stated max_slope " +
                         std::to_string(max_slope * 180.0 / kPi) + " deg");
  }
};

}  // namespace sim
}  // namespace lpv_tracker
