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
// verify_slope_region() computes the same figures for the inclined-plane model
// (inclined_error_model.hpp, docs/design.md section 3.10) over (v_r0, theta, omega_r).
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/gain_schedule.hpp"
#include "lpv_tracker/inclined_error_model.hpp"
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
  Scalar theta = Scalar(0);    ///< inclination [rad] (0 on the flat model)
};

/// Inclination range of the slope check: n_theta values of theta spanning
/// [-theta_max, theta_max], both ends included.
template <typename Scalar = double>
struct SlopeRange {
  Scalar theta_max = Scalar(0);  ///< [rad], in (0, pi/2)
  int n_theta = 61;              ///< >= 2
  OmegaCommand command = OmegaCommand::body_rate;

  void validate() const {
    if (!is_finite(theta_max) || !(theta_max > Scalar(0)) ||
        !(theta_max < pi<Scalar>() / Scalar(2)))
      throw std::invalid_argument("SlopeRange.theta_max: must be in (0, pi/2) [rad]");
    if (n_theta < 2) throw std::invalid_argument("SlopeRange.n_theta: must be >= 2");
  }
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

namespace detail {
template <typename Scalar>
inline Scalar grid_value(const Scalar& a, const Scalar& b, int i, int n) {
  if (n <= 1) return a;
  if (i == n - 1) return b;
  return a + (b - a) * Scalar(i) / Scalar(n - 1);
}

template <typename Scalar>
inline void accumulate(RegionReport<Scalar>& rep, const Matrix3<Scalar>& closed_loop,
                       const OperatingPoint<Scalar>& op) {
  Scalar re, mod, ang;
  pole_figures<Scalar>(closed_loop, re, mod, ang);
  const bool first = rep.points == 0;
  if (first || re > rep.max_real) rep.max_real = re, rep.worst_real_at = op;
  if (first || mod > rep.max_modulus) rep.max_modulus = mod, rep.worst_modulus_at = op;
  if (first || ang > rep.max_angle_deg) rep.max_angle_deg = ang, rep.worst_angle_at = op;
  ++rep.points;
}

template <typename Scalar>
inline void judge(RegionReport<Scalar>& rep, const DRegion<Scalar>& region) {
  if (region.strip_h) rep.strip_ok = rep.max_real < *region.strip_h;
  if (region.disk_r) rep.disk_ok = rep.max_modulus < *region.disk_r;
  if (region.cone_deg) rep.cone_ok = rep.max_angle_deg < *region.cone_deg;
}
}  // namespace detail

/// The figures of RegionReport for the inclined-plane model: poles of
/// inclined_closed_loop_matrix(v_r0, omega_r, theta, K) with K = applied_gain(schedule, v_r0,
/// theta), v_r0 over the grid's p values, omega_r over its omega_r values and theta over
/// `slope`. Throws std::invalid_argument on an invalid schedule, region, grid or slope range.
template <typename Scalar = double>
RegionReport<Scalar> verify_slope_region(const GainSchedule<Scalar>& schedule,
                                         const DRegion<Scalar>& region,
                                         const VerificationGrid<Scalar>& grid,
                                         const SlopeRange<Scalar>& slope) {
  schedule.validate();
  region.validate();
  grid.validate();
  slope.validate();
  RegionReport<Scalar> rep;
  const int n_p = grid.p_max > grid.p_min ? grid.n_p : 1;
  const int n_w = grid.omega_r_max > grid.omega_r_min ? grid.n_omega : 1;
  for (int i = 0; i < n_p; ++i) {
    const Scalar v = detail::grid_value(grid.p_min, grid.p_max, i, n_p);
    for (int k = 0; k < slope.n_theta; ++k) {
      const Scalar th = detail::grid_value(-slope.theta_max, slope.theta_max, k, slope.n_theta);
      const Matrix23<Scalar> K = applied_gain(schedule, v, th);
      for (int j = 0; j < n_w; ++j) {
        const Scalar w = detail::grid_value(grid.omega_r_min, grid.omega_r_max, j, n_w);
        detail::accumulate(rep, inclined_closed_loop_matrix(v, w, th, K, slope.command),
                           OperatingPoint<Scalar>{v, w, th});
      }
    }
  }
  detail::judge(rep, region);
  return rep;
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
