// LPV gain schedule K(p) = K0 + p K1 on p in [p_min, p_max] (paper section 3). The scheduling
// parameter p is the compensated feedforward speed v_r [m/s] of eq. (11).
// A slope-aware schedule (docs/design.md section 3.10) has a second parameter:
// K(p, c) = K0 + p K1 + c K2 with p = v_r0, the reference's ground speed [m/s], in
// [p_min, p_max] and c = cos(theta_hat) in [cos_theta_min, 1].
#pragma once

#include <stdexcept>
#include <string>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// Gain evaluated at one scheduling parameter.
template <typename Scalar = double>
struct ScheduledGain {
  Matrix23<Scalar> K = Matrix23<Scalar>::Zero();  ///< K0 + p_used K1
  Scalar p_used = Scalar(0);                      ///< p after clamping into [p_min, p_max] [m/s]
  Scalar cos_used = Scalar(1);  ///< second parameter after clamping (slope-aware schedule) [-]
  bool clamped = false;         ///< a parameter was outside its range (or non-finite)
};

/// The paper's published LPV gain, eq. (26): K0.
template <typename Scalar = double>
inline Matrix23<Scalar> paper_K0() noexcept {
  Matrix23<Scalar> k;
  k << Scalar(2.85), Scalar(0), Scalar(0), Scalar(0), Scalar(41.54), Scalar(4.66);
  return k;
}

/// The paper's published LPV gain, eq. (26): K1 [per m/s].
template <typename Scalar = double>
inline Matrix23<Scalar> paper_K1() noexcept {
  Matrix23<Scalar> k;
  k << Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(-4.37), Scalar(7.38);
  return k;
}

/// K(p) = K0 + p K1, p in [p_min, p_max]. Defaults are the paper's design (eq. (26),
/// p in [0.2, 0.5] m/s).
template <typename Scalar = double>
struct GainSchedule {
  Scalar p_min = Scalar(0.2);                ///< lower polytope vertex [m/s]
  Scalar p_max = Scalar(0.5);                ///< upper polytope vertex [m/s]
  Matrix23<Scalar> K0 = paper_K0<Scalar>();  ///< constant part; rows (v, omega), cols (e1, e2, e3)
  Matrix23<Scalar> K1 = paper_K1<Scalar>();  ///< part multiplied by p [per m/s]
  bool slope_aware = false;             ///< K2 and the second parameter cos(theta) are used
  Scalar cos_theta_min = Scalar(1);     ///< cos(theta_max) of the slope range, in (0, 1] [-]
  Matrix23<Scalar> K2 = Matrix23<Scalar>::Zero();  ///< part multiplied by cos(theta) [-]

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    if (!is_finite(p_min)) throw std::invalid_argument("GainSchedule.p_min: must be finite");
    if (!is_finite(p_max)) throw std::invalid_argument("GainSchedule.p_max: must be finite");
    if (p_max < p_min) throw std::invalid_argument("GainSchedule.p_max: must be >= p_min");
    if (slope_aware && !(is_finite(cos_theta_min) && cos_theta_min > Scalar(0) &&
                         cos_theta_min <= Scalar(1)))
      throw std::invalid_argument("GainSchedule.cos_theta_min: must be in (0, 1]");
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j) {
        const std::string idx = "(" + std::to_string(i) + "," + std::to_string(j) + ")";
        if (!is_finite(K0(i, j)))
          throw std::invalid_argument("GainSchedule.K0" + idx + ": must be finite");
        if (!is_finite(K1(i, j)))
          throw std::invalid_argument("GainSchedule.K1" + idx + ": must be finite");
        if (!is_finite(K2(i, j)))
          throw std::invalid_argument("GainSchedule.K2" + idx + ": must be finite");
      }
  }

  /// K(p) with p clamped into [p_min, p_max]; a non-finite p gives p_min. `clamped` reports
  /// either case.
  ScheduledGain<Scalar> at(const Scalar& p) const noexcept {
    ScheduledGain<Scalar> g;
    if (!is_finite(p) || p < p_min) {
      g.p_used = p_min;
      g.clamped = true;
    } else if (p > p_max) {
      g.p_used = p_max;
      g.clamped = true;
    } else {
      g.p_used = p;
    }
    g.K = K0 + g.p_used * K1;
    return g;
  }

  /// Slope-aware K(p, c) = K0 + p K1 + c K2 with p clamped into [p_min, p_max] and
  /// c = cos(theta) into [cos_theta_min, 1] (a non-finite value gives the lower end);
  /// `clamped` reports either. A one-parameter schedule (slope_aware false) ignores c: at(p).
  ScheduledGain<Scalar> at(const Scalar& p, const Scalar& c) const noexcept {
    ScheduledGain<Scalar> g = at(p);
    if (!slope_aware) return g;
    if (!is_finite(c) || c < cos_theta_min) {
      g.cos_used = cos_theta_min;
      g.clamped = true;
    } else if (c > Scalar(1)) {
      g.cos_used = Scalar(1);
      g.clamped = true;
    } else {
      g.cos_used = c;
    }
    g.K += g.cos_used * K2;
    return g;
  }

  /// Gain at the lower vertex, K0 + p_min K1.
  Matrix23<Scalar> vertex_min() const noexcept { return K0 + p_min * K1; }
  /// Gain at the upper vertex, K0 + p_max K1.
  Matrix23<Scalar> vertex_max() const noexcept { return K0 + p_max * K1; }
};

}  // namespace lpv_tracker
