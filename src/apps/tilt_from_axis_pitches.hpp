// Roll and pitch from two instances of a pitch-only (2-state) estimator, one per horizontal IMU
// axis (lpv_estimate). A pitch estimator estimates the tilt of the IMU's x axis,
// theta = asin(x_b . z_world) (docs/design.md section 2). Fed the sample in the IMU frame turned
// by +90 deg about z (x' = y, y' = -x, z' = z), the same estimator gives the tilt of the y axis,
// beta = asin(y_b . z_world); its pitch rate -omega'_y is then omega_x, the roll rate at zero
// pitch. The vertical in the IMU frame is g_b = (sin theta, sin beta, +sqrt(1 - ...)) (the IMU
// z axis taken to point up), hence roll phi = atan2(g_y, g_z) (ZYX, left side up) and pitch theta.
// Each instance ignores the coupling of the other axis (omega_z g_y in d(sin theta)/dt): this is
// what a pitch-only filter can do, not a roll/pitch filter.
#pragma once

#include <algorithm>
#include <cmath>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace apps {

/// The sample in the IMU frame turned by +90 deg about z: x' = y, y' = -x, z' = z.
inline ImuSample<double> turned_to_y_axis(const ImuSample<double>& s) noexcept {
  ImuSample<double> t;
  t.specific_force = {s.specific_force.y(), -s.specific_force.x(), s.specific_force.z()};
  t.angular_rate = {s.angular_rate.y(), -s.angular_rate.x(), s.angular_rate.z()};
  return t;
}

struct RollPitch {
  double roll = 0.0;   ///< phi [rad], ZYX, positive left side up
  double pitch = 0.0;  ///< theta [rad], positive nose up (paper sign)
};

/// Roll and pitch from the tilts of the x axis (theta) and of the y axis (beta) [rad]. When the
/// two tilts are inconsistent (sin^2 theta + sin^2 beta > 1) g_z is taken as 0.
inline RollPitch roll_pitch_from_axis_tilts(double theta, double beta) noexcept {
  const double gx = std::sin(theta);
  const double gy = std::sin(beta);
  const double gz = std::sqrt(std::max(0.0, 1.0 - gx * gx - gy * gy));
  RollPitch rp;
  rp.pitch = std::asin(std::clamp(gx, -1.0, 1.0));
  rp.roll = std::atan2(gy, gz);
  return rp;
}

}  // namespace apps
}  // namespace lpv_tracker
