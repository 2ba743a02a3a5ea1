// Wheel odometry of a differential-drive robot, optionally corrected for the inclination.
// Per update, from the wheel angle increments d_l, d_r [rad]:
//   ds = r (d_l + d_r) / 2          distance rolled along the surface [m]
//   dg = (r / b) (d_r - d_l)         rotation about the body z axis [rad]
// Without tilt correction (the planar model, eq. (1)): ground distance dp = ds, dpsi = dg.
// With tilt correction (eq. (5), theta_hat = estimated inclination [rad], + = climbing):
//   dp = ds cos(theta_hat),  dz = ds sin(theta_hat),
//   dpsi = dg cos(phi_hat) / cos(theta_hat)   (body_rate.hpp: a turn dg about the body z axis
//                                 turns the ground-plane heading by dg cos(phi) / cos(theta);
//                                 phi_hat = estimated roll [rad], 0 when none is given).
// The planar step is the exact arc for constant rates: dx = dp sinc(dpsi/2) cos(psi + dpsi/2).
#pragma once

#include <cmath>
#include <stdexcept>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/body_rate.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct WheelOdometryConfig {
  Scalar wheel_radius = Scalar(0.075);  ///< r [m], > 0
  Scalar track_width = Scalar(0.34);    ///< b, distance between the wheel contact points [m], > 0
  bool tilt_correction = true;          ///< use theta_hat (see the header comment)
  /// |theta_hat| and |phi_hat| are clamped here for the correction [rad], in (0, pi/2).
  Scalar max_tilt = Scalar(1.2);

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    if (!is_finite(wheel_radius) || !(wheel_radius > Scalar(0)))
      throw std::invalid_argument("WheelOdometryConfig.wheel_radius: must be finite and > 0 [m]");
    if (!is_finite(track_width) || !(track_width > Scalar(0)))
      throw std::invalid_argument("WheelOdometryConfig.track_width: must be finite and > 0 [m]");
    if (!is_finite(max_tilt) || !(max_tilt > Scalar(0)) || !(max_tilt < pi<Scalar>() / Scalar(2)))
      throw std::invalid_argument("WheelOdometryConfig.max_tilt: must be in (0, pi/2) [rad]");
  }
};

template <typename Scalar = double>
class WheelOdometry {
 public:
  /// Throws std::invalid_argument for an invalid config.
  explicit WheelOdometry(const WheelOdometryConfig<Scalar>& config,
                         const TiltedPose<Scalar>& start = TiltedPose<Scalar>{})
      : config_(config), pose_(start) {
    config_.validate();
  }

  /// Restarts at `pose` with the encoders reading (left, right) [rad].
  void reset(const TiltedPose<Scalar>& pose, const Scalar& left_angle,
             const Scalar& right_angle) noexcept {
    pose_ = pose;
    left_ = left_angle;
    right_ = right_angle;
    has_angles_ = true;
  }

  /// Update from absolute wheel angles [rad] (encoders, + = forward). The first call after
  /// construction only latches the angles. Non-finite input is ignored (returns false).
  bool update_angles(const Scalar& left_angle, const Scalar& right_angle, const Scalar& theta_hat,
                     const Scalar& phi_hat = Scalar(0)) noexcept {
    if (!is_finite(left_angle) || !is_finite(right_angle)) return false;
    if (!has_angles_) {
      left_ = left_angle;
      right_ = right_angle;
      has_angles_ = true;
      return true;
    }
    const Scalar dl = left_angle - left_;
    const Scalar dr = right_angle - right_;
    left_ = left_angle;
    right_ = right_angle;
    return update_increments(dl, dr, theta_hat, phi_hat);
  }

  /// Update from wheel angle increments [rad], the inclination estimate theta_hat [rad] and the
  /// roll estimate phi_hat [rad] (+ = left side up).
  /// Non-finite input, or an update that would make the pose non-finite (absurd increments),
  /// is ignored (returns false).
  bool update_increments(const Scalar& d_left, const Scalar& d_right, const Scalar& theta_hat,
                         const Scalar& phi_hat = Scalar(0)) noexcept {
    using std::cos;
    using std::sin;
    if (!is_finite(d_left) || !is_finite(d_right)) return false;
    const Scalar r = config_.wheel_radius;
    const Scalar ds = r * (d_left + d_right) / Scalar(2);
    const Scalar dg = r * (d_right - d_left) / config_.track_width;
    Scalar dp = ds;
    Scalar dpsi = dg;
    TiltedPose<Scalar> next = pose_;
    if (config_.tilt_correction) {
      if (!is_finite(theta_hat) || !is_finite(phi_hat)) return false;
      const Scalar th = clamp_tilt(theta_hat, config_.max_tilt);
      dp = ds * cos(th);
      dpsi = yaw_rate_from_body_rate(dg, th, clamp_tilt(phi_hat, config_.max_tilt));
      next.z += ds * sin(th);
    }
    const Scalar half = dpsi / Scalar(2);
    const Scalar chord = dp * sinc(half);
    next.x += chord * cos(pose_.psi + half);
    next.y += chord * sin(pose_.psi + half);
    next.psi = wrap_angle(pose_.psi + dpsi);
    const Scalar distance = distance_ + ds;
    if (!is_finite(next.x) || !is_finite(next.y) || !is_finite(next.z) || !is_finite(next.psi) ||
        !is_finite(distance))
      return false;
    pose_ = next;
    distance_ = distance;
    return true;
  }

  const TiltedPose<Scalar>& pose() const noexcept { return pose_; }
  Pose2<Scalar> pose2() const noexcept { return {pose_.x, pose_.y, pose_.psi}; }
  /// Total signed distance rolled along the surface [m].
  Scalar distance() const noexcept { return distance_; }
  const WheelOdometryConfig<Scalar>& config() const noexcept { return config_; }

 private:
  WheelOdometryConfig<Scalar> config_;
  TiltedPose<Scalar> pose_;
  Scalar left_ = Scalar(0);
  Scalar right_ = Scalar(0);
  bool has_angles_ = false;
  Scalar distance_ = Scalar(0);
};

}  // namespace lpv_tracker
