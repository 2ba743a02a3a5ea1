// Angle helpers: pi, wrapping into (-pi, pi], sinc with a Taylor branch.
#pragma once

#include <cmath>

namespace lpv_tracker {

/// pi in the requested scalar type.
template <typename Scalar = double>
inline Scalar pi() noexcept {
  return Scalar(3.14159265358979323846264338327950288);
}

/// Degrees -> radians.
template <typename Scalar = double>
inline Scalar deg_to_rad(const Scalar& deg) noexcept {
  return deg * (pi<Scalar>() / Scalar(180));
}

/// Radians -> degrees.
template <typename Scalar = double>
inline Scalar rad_to_deg(const Scalar& rad) noexcept {
  return rad * (Scalar(180) / pi<Scalar>());
}

/// Wraps an angle [rad] into (-pi, pi]. +pi stays +pi, -pi maps to +pi. Non-finite stays
/// non-finite.
template <typename Scalar = double>
inline Scalar wrap_angle(const Scalar& angle) noexcept {
  using std::ceil;
  const Scalar p = pi<Scalar>();
  const Scalar two_pi = Scalar(2) * p;
  Scalar r = angle;
  if (r > p || r <= -p) {
    r = angle - two_pi * ceil((angle - p) / two_pi);
    // Guard the rounding at the interval ends.
    if (r > p) r -= two_pi;
    if (r <= -p) r += two_pi;
  }
  return r;
}

/// sinc(x) = sin(x) / x with sinc(0) = 1; Taylor branch for |x| < 1e-2 (truncation < 1e-15).
template <typename Scalar = double>
inline Scalar sinc(const Scalar& x) noexcept {
  using std::abs;
  using std::sin;
  if (abs(x) < Scalar(1e-2)) {
    const Scalar x2 = x * x;
    return Scalar(1) - x2 / Scalar(6) + x2 * x2 / Scalar(120);
  }
  return sin(x) / x;
}

}  // namespace lpv_tracker
