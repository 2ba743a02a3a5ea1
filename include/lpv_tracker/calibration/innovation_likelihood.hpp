// Prediction-error likelihood of the pitch Kalman filter, eqs. (23)-(25): for a recording of
// IMU samples at a constant period Ts, the core's KalmanPitchFilter<Scalar> runs over the
// samples and every fused accelerometer measurement adds
//   -log p(y_k | y_1..k-1) = 0.5 (log(2 pi S_k) + nu_k^2 / S_k)    [nu_k rad, S_k rad^2]
// (nu_k innovation, S_k = P00- + R its variance). The sum, minimised over
// p = (log R, log q, b_0), gives the maximum-likelihood R = Var(eta_a) [rad^2], process-noise
// scale q of eq. (25) and initial gyro bias b_0 [rad/s, paper sign]. Templated on the scalar,
// so with ceres::Jet the gradient is exact (no finite differences, no copy of the filter).
// Logarithms keep R > 0 and q > 0. Eigen + std only.
#pragma once

#include <cmath>
#include <cstddef>

#include "lpv_tracker/kalman_pitch_filter.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace calibration {

/// Index of each entry of the parameter vector p.
enum PitchParam : int {
  kLogR = 0,         ///< log R, R [rad^2]
  kLogQ = 1,         ///< log q, q of eq. (25)
  kInitialBias = 2,  ///< b_0 [rad/s], the paper-sign gyro bias at the first sample
  kNumPitchParams = 3
};

/// Samples at a constant period (not owned).
struct ImuSequence {
  const ImuSample<double>* samples = nullptr;
  std::size_t size = 0;
  double period = 0.0;  ///< Ts [s] > 0
};

/// The filter configuration for parameters p: base with r = exp(p[kLogR]),
/// q = exp(p[kLogQ]), initial_bias = p[kInitialBias] and no innovation gate (a gated filter
/// has no proper likelihood). False (cfg untouched) when R or q is not a finite positive
/// number or the base is invalid.
template <typename Scalar>
bool make_kalman_config(const Scalar* p, const KalmanPitchConfig<double>& base,
                        KalmanPitchConfig<Scalar>* cfg) noexcept {
  using std::exp;
  const Scalar r = exp(p[kLogR]);
  const Scalar q = exp(p[kLogQ]);
  if (!is_finite(r) || !(r > Scalar(0)) || !is_finite(q) || !(q > Scalar(0)) ||
      !is_finite(p[kInitialBias]))
    return false;
  KalmanPitchConfig<Scalar> c;
  c.q = q;
  c.r = r;
  c.initial_pitch = Scalar(base.initial_pitch);
  c.initial_bias = p[kInitialBias];
  c.p0_pitch = Scalar(base.p0_pitch);
  c.p0_bias = Scalar(base.p0_bias);
  c.init_pitch_from_accel = base.init_pitch_from_accel;
  c.min_specific_force = Scalar(base.min_specific_force);
  c.innovation_gate = Scalar(0);
  try {
    c.validate();
  } catch (...) {
    return false;
  }
  *cfg = c;
  return true;
}

/// Runs KalmanPitchFilter<Scalar>(cfg) over seq and calls visit(k, estimate, filter) after
/// each sample k. cfg must be valid (make_kalman_config). No heap allocation.
template <typename Scalar, typename Visitor>
void run_kalman_filter(const KalmanPitchConfig<Scalar>& cfg, const ImuSequence& seq,
                       Visitor&& visit) {
  KalmanPitchFilter<Scalar> filter(cfg);
  const Scalar dt(seq.period);
  ImuSample<Scalar> s;
  for (std::size_t k = 0; k < seq.size; ++k) {
    s.specific_force = seq.samples[k].specific_force.template cast<Scalar>();
    s.angular_rate = seq.samples[k].angular_rate.template cast<Scalar>();
    const PitchEstimate<Scalar> e = filter.update(s, k == 0 ? Scalar(0) : dt);
    visit(k, e, filter);
  }
}

/// The negative log-likelihood sum of the innovations, as a Ceres-style functor:
/// bool operator()(const T* p, T* cost). Returns false when p is out of the domain or the
/// sum is not finite.
class InnovationNegLogLikelihood {
 public:
  /// seq: the recording (kept by pointer); base: the fixed filter settings (p0_pitch,
  /// p0_bias, init_pitch_from_accel, min_specific_force).
  InnovationNegLogLikelihood(const ImuSequence& seq, const KalmanPitchConfig<double>& base)
      : seq_(seq), base_(base) {}

  template <typename T>
  bool operator()(const T* p, T* cost) const {
    using std::log;
    KalmanPitchConfig<T> cfg;
    if (!make_kalman_config(p, base_, &cfg)) return false;
    const T two_pi(6.283185307179586);
    T sum(0);
    std::size_t used = 0;
    run_kalman_filter(cfg, seq_,
                      [&](std::size_t, const PitchEstimate<T>& e, const KalmanPitchFilter<T>&) {
                        if (e.status != EstimatorStatus::ok) return;  // no measurement fused
                        const T& S = e.innovation_variance;
                        sum += T(0.5) * (log(two_pi * S) + e.innovation * e.innovation / S);
                        ++used;
                      });
    *cost = sum;
    return used > 0 && is_finite(sum);
  }

  const ImuSequence& sequence() const noexcept { return seq_; }
  const KalmanPitchConfig<double>& base() const noexcept { return base_; }

 private:
  ImuSequence seq_;
  KalmanPitchConfig<double> base_;
};

}  // namespace calibration
}  // namespace lpv_tracker
