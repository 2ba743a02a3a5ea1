// Configuration-time check that a gain schedule places the closed-loop poles of the linearised
// error model, eig(A(p, omega_r) - B K(p)) with A, B of eq. (10), inside a D-region
// (paper section 3.1, Chilali & Gahinet 1996), on a dense grid of (p, omega_r). Not for the
// control loop (uses Eigen::EigenSolver).
//
// Figures (the Python synthesis tool computes the same ones), over all grid points and poles:
//   max_real      = max Re(lambda)                                      [1/s]
//   max_modulus   = max |lambda|                                        [1/s]
//   max_angle_deg = max atan2(|Im(lambda)|, -Re(lambda)) in degrees: the angle from the negative
//                   real axis (0 for a stable real pole, 90 on the imaginary axis, 180 for an
//                   unstable real pole)                                 [deg]
// Constraints (strict, as the LMIs): strip max_real < strip_h (eq. 17), cone max_angle_deg <
// cone_deg (eq. 18), disk max_modulus < disk_r (eq. 19). An absent constraint counts as met.
// K(p) is the gain the controller applies, i.e. GainSchedule::at(p) (clamped to its range).
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/gain_schedule.hpp"
#include "lpv_tracker/tracking_error.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// D-region: any subset of strip Re < h, disk |lambda| < r, cone of half-angle cone_deg.
template <typename Scalar = double>
struct DRegion {
  std::optional<Scalar> strip_h;   ///< h < 0 [1/s], eq. (17)
  std::optional<Scalar> disk_r;    ///< r > 0 [1/s], eq. (19)
  std::optional<Scalar> cone_deg;  ///< phi in (0, 90) [deg], eq. (18)

  /// The paper's region: h = -1.7, r = 5, phi = 25 deg.
  static DRegion paper() { return DRegion{Scalar(-1.7), Scalar(5), Scalar(25)}; }

  void validate() const {
    if (strip_h && (!is_finite(*strip_h) || !(*strip_h < Scalar(0))))
      throw std::invalid_argument("DRegion.strip_h: must be finite and < 0 [1/s]");
    if (disk_r && (!is_finite(*disk_r) || !(*disk_r > Scalar(0))))
      throw std::invalid_argument("DRegion.disk_r: must be finite and > 0 [1/s]");
    if (cone_deg &&
        (!is_finite(*cone_deg) || !(*cone_deg > Scalar(0)) || !(*cone_deg < Scalar(90))))
      throw std::invalid_argument("DRegion.cone_deg: must be in (0, 90) [deg]");
  }
};

/// Grid of operating points: n_p values of p spanning [p_min, p_max] and n_omega values of
/// omega_r spanning [omega_r_min, omega_r_max], both ends included (a single value, whatever
/// n says, if min == max).
template <typename Scalar = double>
struct VerificationGrid {
  Scalar p_min = Scalar(0.2);      ///< [m/s]
  Scalar p_max = Scalar(0.5);      ///< [m/s]
  Scalar omega_r_min = Scalar(0);  ///< [rad/s]
  Scalar omega_r_max = Scalar(0);  ///< [rad/s]
  int n_p = 101;                   ///< >= 1 (>= 2 if p_min < p_max)
  int n_omega = 21;                ///< >= 1 (>= 2 if omega_r_min < omega_r_max)

  void validate() const {
    if (!is_finite(p_min) || !is_finite(p_max) || p_max < p_min)
      throw std::invalid_argument("VerificationGrid.p_max: need finite p_min <= p_max");
    if (!is_finite(omega_r_min) || !is_finite(omega_r_max) || omega_r_max < omega_r_min)
      throw std::invalid_argument(
          "VerificationGrid.omega_r_max: need finite omega_r_min <= omega_r_max");
    if (n_p < 1 || (p_max > p_min && n_p < 2))
      throw std::invalid_argument("VerificationGrid.n_p: must be >= 2 for a non-empty range");
    if (n_omega < 1 || (omega_r_max > omega_r_min && n_omega < 2))
      throw std::invalid_argument("VerificationGrid.n_omega: must be >= 2 for a non-empty range");
  }
};

/// An operating point of the grid.
template <typename Scalar = double>
struct OperatingPoint {
  Scalar p = Scalar(0);        ///< [m/s]
  Scalar omega_r = Scalar(0);  ///< [rad/s]
};

template <typename Scalar = double>
struct RegionReport {
  Scalar max_real = Scalar(0);       ///< worst (largest) real part [1/s]
  Scalar max_modulus = Scalar(0);    ///< worst (largest) modulus [1/s]
  Scalar max_angle_deg = Scalar(0);  ///< worst angle from the negative real axis [deg]
  OperatingPoint<Scalar> worst_real_at;
  OperatingPoint<Scalar> worst_modulus_at;
  OperatingPoint<Scalar> worst_angle_at;
  bool strip_ok = true;  ///< max_real < strip_h (true if no strip)
  bool disk_ok = true;   ///< max_modulus < disk_r (true if no disk)
  bool cone_ok = true;   ///< max_angle_deg < cone_deg (true if no cone)
  int points = 0;        ///< number of grid points evaluated
  bool ok() const noexcept { return strip_ok && disk_ok && cone_ok; }
};

/// The three figures for one closed-loop matrix.
template <typename Scalar = double>
inline void pole_figures(const Matrix3<Scalar>& closed_loop, Scalar& max_real, Scalar& max_modulus,
                         Scalar& max_angle_deg) {
  using std::abs;
  using std::atan2;
  Eigen::EigenSolver<Matrix3<Scalar>> es(closed_loop, false);
  const auto ev = es.eigenvalues();
  max_real = -std::numeric_limits<Scalar>::infinity();
  max_modulus = Scalar(0);
  max_angle_deg = Scalar(0);
  for (int i = 0; i < 3; ++i) {
    const Scalar re = ev(i).real();
    const Scalar im = ev(i).imag();
    max_real = std::max(max_real, re);
    max_modulus = std::max(max_modulus, std::abs(ev(i)));
    max_angle_deg = std::max(max_angle_deg, rad_to_deg(atan2(abs(im), -re)));
  }
}

/// Evaluates the figures of RegionReport over the grid. Throws std::invalid_argument on an
/// invalid schedule, region or grid.
template <typename Scalar = double>
RegionReport<Scalar> verify_region(const GainSchedule<Scalar>& schedule,
                                   const DRegion<Scalar>& region,
                                   const VerificationGrid<Scalar>& grid) {
  schedule.validate();
  region.validate();
  grid.validate();
  RegionReport<Scalar> rep;
  rep.max_real = -std::numeric_limits<Scalar>::infinity();
  rep.max_modulus = Scalar(0);
  rep.max_angle_deg = Scalar(0);
  auto lin = [](const Scalar& a, const Scalar& b, int i, int n) {
    if (n <= 1) return a;
    if (i == n - 1) return b;
    return a + (b - a) * Scalar(i) / Scalar(n - 1);
  };
  // A degenerate range (min == max) is a single point whatever n says.
  const int n_p = grid.p_max > grid.p_min ? grid.n_p : 1;
  const int n_w = grid.omega_r_max > grid.omega_r_min ? grid.n_omega : 1;
  bool first = true;
  for (int i = 0; i < n_p; ++i) {
    const Scalar p = lin(grid.p_min, grid.p_max, i, n_p);
    const Matrix23<Scalar> K = schedule.at(p).K;
    for (int j = 0; j < n_w; ++j) {
      const Scalar w = lin(grid.omega_r_min, grid.omega_r_max, j, n_w);
      Scalar re, mod, ang;
      pole_figures<Scalar>(closed_loop_matrix(p, w, K), re, mod, ang);
      const OperatingPoint<Scalar> op{p, w};
      if (first || re > rep.max_real) rep.max_real = re, rep.worst_real_at = op;
      if (first || mod > rep.max_modulus) rep.max_modulus = mod, rep.worst_modulus_at = op;
      if (first || ang > rep.max_angle_deg) rep.max_angle_deg = ang, rep.worst_angle_at = op;
      first = false;
      ++rep.points;
    }
  }
  if (region.strip_h) rep.strip_ok = rep.max_real < *region.strip_h;
  if (region.disk_r) rep.disk_ok = rep.max_modulus < *region.disk_r;
  if (region.cone_deg) rep.cone_ok = rep.max_angle_deg < *region.cone_deg;
  return rep;
}

}  // namespace lpv_tracker
