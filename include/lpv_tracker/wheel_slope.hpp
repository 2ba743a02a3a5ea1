// The slope under the driven wheels from the chassis pitch and the wheel odometry (not in the
// paper; docs/design.md section 11 "Creases"). The chassis rests on the driven wheels and on a
// caster a wheelbase L ahead, so its pitch is the secant slope of the ground between the two
// contacts, asin((z(s + L) - z(s)) / L) for the wheels at path distance s. On a straight run that
// secant, centred on s + L/2, leads the slope under the wheels by half a wheelbase: the chassis
// pitch recorded when the wheels were at s - L/2 is the secant centred on s. At a crease it turns
// the chassis pitch's one-sided error (up to the whole slope change for a wheelbase before the
// wheels reach it) into a ramp centred on the crease. WheelSlopeDelay keeps the chassis pitch
// against the forward wheel distance and returns it delay_distance (default L/2) back.
// Fixed capacity, noexcept, allocation-free. A robot driving backwards gets the pitch of its last
// forward positions (the caster then trails; the delay cannot look ahead).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct WheelSlopeConfig {
  /// How far back along the path [m] the chassis pitch is taken: half the wheel-caster distance.
  Scalar delay_distance = Scalar(0.165);

  /// Throws std::invalid_argument naming the field.
  void validate() const {
    if (!is_finite(delay_distance) || !(delay_distance > Scalar(0)) ||
        delay_distance > Scalar(10))
      throw std::invalid_argument(
          "WheelSlopeConfig.delay_distance: must be finite and in (0, 10] [m]");
  }
};

template <typename Scalar = double>
class WheelSlopeDelay {
 public:
  /// Samples kept over delay_distance (spacing delay_distance / (kCapacity - 2)).
  static constexpr std::size_t kCapacity = 64;

  explicit WheelSlopeDelay(const WheelSlopeConfig<Scalar>& cfg = {}) : cfg_(cfg) {
    cfg_.validate();
    spacing_ = cfg_.delay_distance / Scalar(kCapacity - 2);
  }

  const WheelSlopeConfig<Scalar>& config() const noexcept { return cfg_; }

  /// Forgets the history: the robot stands on a uniform slope theta [rad].
  void reset(const Scalar& theta) noexcept {
    count_ = 0;
    head_ = 0;
    distance_ = Scalar(0);
    push(Scalar(0), is_finite(theta) ? theta : Scalar(0));
  }

  /// One control period: the wheels advanced by ds [m] (signed, the mean of both wheels), the
  /// chassis pitch is theta [rad]. Returns the slope estimate under the wheels [rad]. A
  /// non-finite input is ignored (the last estimate is returned).
  Scalar update(const Scalar& ds, const Scalar& theta) noexcept {
    if (count_ == 0) reset(theta);
    if (is_finite(ds)) distance_ += ds;
    if (is_finite(theta) && distance_ >= newest().s + spacing_) push(distance_, theta);
    return at(distance_ - cfg_.delay_distance);
  }

  /// The chassis pitch recorded at forward distance s (linear between samples; the oldest kept
  /// sample before the history, the newest after it).
  Scalar at(const Scalar& s) const noexcept {
    if (count_ == 0) return Scalar(0);
    const Sample* newer = &newest();
    if (s >= newer->s) return newer->theta;
    for (std::size_t i = 1; i < count_; ++i) {
      const Sample& older = sample(i);
      if (s >= older.s) {
        const Scalar w = (s - older.s) / (newer->s - older.s);
        return older.theta + w * (newer->theta - older.theta);
      }
      newer = &older;
    }
    return newer->theta;  // the oldest
  }

  Scalar distance() const noexcept { return distance_; }  ///< forward wheel distance [m]

 private:
  struct Sample {
    Scalar s = Scalar(0);
    Scalar theta = Scalar(0);
  };
  /// i = 0 the newest, count_ - 1 the oldest.
  const Sample& sample(std::size_t i) const noexcept {
    return buf_[(head_ + kCapacity - i) % kCapacity];
  }
  const Sample& newest() const noexcept { return sample(0); }
  void push(const Scalar& s, const Scalar& theta) noexcept {
    if (count_ > 0) head_ = (head_ + 1) % kCapacity;
    buf_[head_] = Sample{s, theta};
    if (count_ < kCapacity) ++count_;
  }

  WheelSlopeConfig<Scalar> cfg_;
  Scalar spacing_ = Scalar(0);
  std::array<Sample, kCapacity> buf_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  Scalar distance_ = Scalar(0);
};

}  // namespace lpv_tracker
