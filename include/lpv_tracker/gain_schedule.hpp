// LPV gain schedule K(p) = K0 + p K1 on p in [p_min, p_max] (paper section 3). The scheduling
// parameter p is the compensated feedforward speed v_r [m/s] of eq. (11).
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
  bool clamped = false;                           ///< p was outside the range (or non-finite)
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

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    if (!is_finite(p_min)) throw std::invalid_argument("GainSchedule.p_min: must be finite");
    if (!is_finite(p_max)) throw std::invalid_argument("GainSchedule.p_max: must be finite");
    if (p_max < p_min) throw std::invalid_argument("GainSchedule.p_max: must be >= p_min");
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j) {
        const std::string idx = "(" + std::to_string(i) + "," + std::to_string(j) + ")";
        if (!is_finite(K0(i, j)))
          throw std::invalid_argument("GainSchedule.K0" + idx + ": must be finite");
        if (!is_finite(K1(i, j)))
          throw std::invalid_argument("GainSchedule.K1" + idx + ": must be finite");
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

  /// Gain at the lower vertex, K0 + p_min K1.
  Matrix23<Scalar> vertex_min() const noexcept { return K0 + p_min * K1; }
  /// Gain at the upper vertex, K0 + p_max K1.
  Matrix23<Scalar> vertex_max() const noexcept { return K0 + p_max * K1; }
};

}  // namespace lpv_tracker
