// Common types of the lpv_tracker core: Eigen aliases, poses, commands, IMU samples and
// reference samples. Conventions (docs/design.md section 2): SI units, world ENU, body FLU,
// psi = yaw, theta = inclination positive when climbing (nose up).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace lpv_tracker {

template <typename Scalar = double>
using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
template <typename Scalar = double>
using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar = double>
using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;
template <typename Scalar = double>
using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
/// 2x3 state-feedback gain: rows (v, omega), columns (e1, e2, e3).
template <typename Scalar = double>
using Matrix23 = Eigen::Matrix<Scalar, 2, 3>;
/// 3x2 input matrix B of eq. (10).
template <typename Scalar = double>
using Matrix32 = Eigen::Matrix<Scalar, 3, 2>;

/// Planar pose in the world frame: position [m], yaw psi [rad].
template <typename Scalar = double>
struct Pose2 {
  Scalar x = Scalar(0);    ///< [m]
  Scalar y = Scalar(0);    ///< [m]
  Scalar psi = Scalar(0);  ///< yaw [rad]
};

/// Pose of the tilted model, eq. (5): planar pose plus height z [m].
template <typename Scalar = double>
struct TiltedPose {
  Scalar x = Scalar(0);    ///< [m]
  Scalar y = Scalar(0);    ///< [m]
  Scalar z = Scalar(0);    ///< [m]
  Scalar psi = Scalar(0);  ///< yaw [rad]
};

/// Body-frame velocity command of a unicycle / differential-drive robot.
template <typename Scalar = double>
struct Command {
  Scalar v = Scalar(0);      ///< linear speed along body x [m/s]
  Scalar omega = Scalar(0);  ///< yaw rate [rad/s]
};

/// One IMU sample in the FLU body frame.
template <typename Scalar = double>
struct ImuSample {
  /// Specific force [m/s^2] (what sensor_msgs/Imu carries): (0, 0, +g) at rest on level ground.
  Vector3<Scalar> specific_force = Vector3<Scalar>::Zero();
  /// Angular rate [rad/s]; a nose-up pitch rate is a negative angular_rate.y().
  Vector3<Scalar> angular_rate = Vector3<Scalar>::Zero();
};

/// The reference at one instant (planar, ground-plane quantities).
template <typename Scalar = double>
struct ReferenceSample {
  Scalar x = Scalar(0);          ///< [m]
  Scalar y = Scalar(0);          ///< [m]
  Scalar psi = Scalar(0);        ///< heading [rad], wrapped into (-pi, pi]
  Scalar v_r0 = Scalar(0);       ///< base feedforward ground speed [m/s], before eq. (11)
  Scalar omega_r = Scalar(0);    ///< feedforward yaw rate = v_r0 * curvature [rad/s]
  Scalar curvature = Scalar(0);  ///< path curvature [1/m], positive = turning left
  Scalar s = Scalar(0);          ///< arc length from the start [m]
  std::size_t segment = 0;       ///< index of the segment the sample lies on
  bool finished = false;         ///< true once t >= the trajectory's duration
};

/// isfinite usable with double, float and AD scalars (found by ADL, e.g. ceres::isfinite).
template <typename Scalar>
inline bool is_finite(const Scalar& value) noexcept {
  using std::isfinite;
  return isfinite(value);
}

/// x - x: 0 for a finite x, NaN for an infinite or NaN one (IEEE arithmetic).
template <typename Scalar>
inline Scalar finite_zero(const Scalar& x) noexcept {
  return x - x;
}
template <typename Scalar, typename... Rest>
inline Scalar finite_zero(const Scalar& a, const Scalar& b, const Rest&... rest) noexcept {
  if constexpr (sizeof...(rest) == 0)
    return (a - a) + (b - b);
  else
    return ((a - a) + (b - b)) + finite_zero(rest...);  // in pairs: short dependency chains
}

/// True when every value is finite, with one is_finite test: the sum of the x - x is 0 when
/// all are finite and NaN otherwise (every term is 0 or NaN, so the sum cannot overflow).
template <typename Scalar, typename... Rest>
inline bool all_finite(const Scalar& x, const Rest&... rest) noexcept {
  return is_finite(finite_zero(x, rest...));
}

}  // namespace lpv_tracker
