// The mounting of an IMU on the body (docs/design.md section 12.2): the rotation
// R_bs = Rz(yaw) Ry(-pitch) Rx(roll) takes sensor axes to body axes (FLU), v_body = R_bs v_sensor,
// for the mounting offsets (ZYX, the signs of docs/design.md section 2):
//   roll  [rad] about body x, positive when the sensor's left side is up,
//   pitch [rad] positive when the sensor's nose is up (a turn of -pitch about body y),
//   yaw   [rad] about body z, positive to the left.
// A sensor nose up by pitch on level ground reads a_x = +g sin(pitch): eq. (21) sees +pitch.
// ImuCorrection applies a calibrated mounting and gyro bias to every sample before the
// estimators (sim::Estimators::update). Templated on the scalar (ceres::Jet in the calibration).
#pragma once

#include <cmath>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// R_bs (body <- sensor) of the mounting offsets [rad].
template <typename Scalar>
Matrix3<Scalar> imu_mounting_rotation(const Scalar& roll, const Scalar& pitch,
                                      const Scalar& yaw) noexcept {
  using std::cos;
  using std::sin;
  const Scalar cr = cos(roll), sr = sin(roll);
  const Scalar cp = cos(pitch), sp = sin(pitch);  // Ry(-pitch): sin(-pitch) = -sp
  const Scalar cy = cos(yaw), sy = sin(yaw);
  Matrix3<Scalar> rx, ry, rz;
  rx << Scalar(1), Scalar(0), Scalar(0), Scalar(0), cr, -sr, Scalar(0), sr, cr;
  ry << cp, Scalar(0), -sp, Scalar(0), Scalar(1), Scalar(0), sp, Scalar(0), cp;
  rz << cy, -sy, Scalar(0), sy, cy, Scalar(0), Scalar(0), Scalar(0), Scalar(1);
  return rz * ry * rx;
}

/// The offsets (roll, pitch, yaw) [rad] of a rotation R_bs (inverse of imu_mounting_rotation
/// for |pitch| < pi/2).
template <typename Scalar>
Vector3<Scalar> imu_mounting_offsets(const Matrix3<Scalar>& r) noexcept {
  using std::asin;
  using std::atan2;
  return {atan2(r(2, 1), r(2, 2)), asin(r(2, 0)), atan2(r(1, 0), r(0, 0))};
}

/// A calibrated IMU: samples in sensor axes become body samples
///   specific force f_b = R_bs f_s,   rate w_b = R_bs (w_s - b_g)   [m/s^2, rad/s],
/// b_g the gyro bias in sensor axes. The default is the identity (no correction).
template <typename Scalar = double>
struct ImuCorrection {
  Matrix3<Scalar> rotation = Matrix3<Scalar>::Identity();  ///< R_bs
  Vector3<Scalar> gyro_bias = Vector3<Scalar>::Zero();     ///< b_g, sensor axes [rad/s]

  /// From mounting offsets [rad] and a gyro bias [rad/s].
  static ImuCorrection from_offsets(const Vector3<Scalar>& roll_pitch_yaw,
                                    const Vector3<Scalar>& bias) noexcept {
    ImuCorrection c;
    c.rotation = imu_mounting_rotation(roll_pitch_yaw(0), roll_pitch_yaw(1), roll_pitch_yaw(2));
    c.gyro_bias = bias;
    return c;
  }

  /// True when it changes nothing (the samples are used as given).
  bool is_identity() const noexcept {
    return rotation == Matrix3<Scalar>::Identity() && gyro_bias == Vector3<Scalar>::Zero();
  }

  /// The sample in body axes. noexcept, allocation-free; non-finite input stays non-finite
  /// (the estimators flag it).
  ImuSample<Scalar> to_body(const ImuSample<Scalar>& s) const noexcept {
    ImuSample<Scalar> b;
    b.specific_force = rotation * s.specific_force;
    b.angular_rate = rotation * (s.angular_rate - gyro_bias);
    return b;
  }
};

}  // namespace lpv_tracker
