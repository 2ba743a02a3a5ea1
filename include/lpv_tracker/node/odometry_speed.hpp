// The wheel odometry's speed at an IMU sample's stamp, for the odometry-aided inclination filter
// in the controller node (inclination_filter.hpp, docs/design.md section 3.11): the odometry
// (nav_msgs/Odometry twist.linear.x, the encoders' r (w_l + w_r) / 2 [m/s]) and the IMU arrive
// as separate streams, each at its own rate.
//
// Alignment: the speed at IMU stamp t is the line through the two newest odometry messages
// stamped strictly before t, (t0, v0) and (t1, v1), evaluated one odometry period late, at
// t - (t1 - t0) clamped to [t0, t1]: the odometry's piecewise-linear speed delayed by one
// period, continuous as new messages arrive (with the streams at the same rate: v1, held). The
// filter differences the speeds of consecutive IMU samples, so its dv/dt is the slope between
// consecutive odometry messages, one odometry period late, without the noise gain of an
// extrapolation to t (docs/design.md section 3.11 has the figures). Only messages stamped
// before t count, so the speed does not depend on whether
// the odometry of t's own instant arrived before or after the IMU sample (in lockstep the plant
// publishes both at the same instant on different topics). With one message before t (or two
// farther apart than max_age) the newest speed is held; with none, or the newest older than
// max_age, there is no odometry (valid false: the filter runs unaided for that sample).
// noexcept, allocation-free.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "lpv_tracker/pitch_estimator.hpp"

namespace lpv_tracker {
namespace node {

class OdometrySpeedHistory {
 public:
  /// An odometry message's speed [m/s] at time t [s]. Non-finite values are ignored; a time
  /// before the newest one (time went back: a looping bag, a restarted simulation) starts the
  /// history again; the same time replaces the newest speed.
  void add(double t, double speed) noexcept {
    if (!std::isfinite(t) || !std::isfinite(speed)) return;
    if (count_ > 0 && t < time(0)) clear();
    if (count_ > 0 && t == time(0)) {
      v_[head_] = speed;
      return;
    }
    head_ = (head_ + 1) % kSize;
    t_[head_] = t;
    v_[head_] = speed;
    if (count_ < kSize) ++count_;
  }

  void clear() noexcept { count_ = 0; }

  /// The speed at IMU stamp t [s] (see the header comment); valid false when no message is
  /// stamped within (t - max_age, t).
  OdometrySample<double> at(double t, double max_age) const noexcept {
    OdometrySample<double> o;
    std::size_t i = 0;  // the newest message stamped before t
    while (i < count_ && !(time(i) < t)) ++i;
    if (i == count_ || !(t - time(i) <= max_age)) return o;
    o.speed = speed(i);
    const double span = i + 1 < count_ ? time(i) - time(i + 1) : 0.0;
    if (span > 0.0 && span <= max_age) {  // the line between them, one span late
      const double tau = std::min(t - span, time(i)) - time(i + 1);  // in (-span, span]
      o.speed = speed(i + 1) + (speed(i) - speed(i + 1)) * std::max(tau, 0.0) / span;
    }
    o.valid = std::isfinite(o.speed);
    return o;
  }

 private:
  static constexpr std::size_t kSize = 4;  ///< the odometry of t's instant may be in already
  /// The k-th newest message's time and speed (k < count_).
  double time(std::size_t k) const noexcept { return t_[(head_ + kSize - k) % kSize]; }
  double speed(std::size_t k) const noexcept { return v_[(head_ + kSize - k) % kSize]; }

  std::array<double, kSize> t_{}, v_{};
  std::size_t head_ = 0, count_ = 0;
};

}  // namespace node
}  // namespace lpv_tracker
