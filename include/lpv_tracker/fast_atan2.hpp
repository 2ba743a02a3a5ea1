// atan2 with a bounded, documented error, for the estimators' eq. (21) theta_a when the
// standard one dominates a step (glibc's atan2f is slow). Range reduction to t = min / max in
// [0, 1] of |y|, |x|, an odd polynomial atan(t) = t P(t^2) (coefficients: a minimax-style fit
// made for this project, weighted least squares on Chebyshev nodes), then the octant.
// Absolute error against the exact atan2 [rad], over the whole plane (tests/unit/test_fast_atan2):
//   float:  P of degree 7 in t^2, at most kFastAtan2MaxError<float>  = 4e-7 (measured 3.1e-7,
//           near 3 pi / 4 where an ulp is 2.4e-7; the fit alone is 3.8e-8, the rest is float
//           rounding; glibc's atan2f measured 3.4e-7 against the exact value the same way);
//   double: P of degree 14 in t^2, at most kFastAtan2MaxError<double> = 1.0e-13 (the fit alone
//           9.1e-14).
// Special values as std::atan2: a NaN gives NaN; (+-0, +-0) and (+-inf, +-inf) are passed to
// std::atan2 (signed zeros, +-pi/4, +-3pi/4); one infinite argument gives the exact axis
// angle; the sign of y (also of a zero) is kept. Float and double only (no AD scalar).
#pragma once

#include <cmath>
#include <type_traits>

namespace lpv_tracker {

/// The documented bound on |fast_atan2(y, x) - atan2(y, x)| [rad].
template <typename Scalar>
constexpr Scalar kFastAtan2MaxError = std::is_same<Scalar, float>::value ? Scalar(4e-7)
                                                                         : Scalar(1.0e-13);

namespace detail {

/// atan(t) / t as a polynomial in u = t^2, t in [0, 1] (Horner).
inline float atan_over_t(float u) noexcept {
  return 0.99999933557431686f +
         u * (-0.33329860768614533f +
              u * (0.19946565475331687f +
                   u * (-0.13908628686823835f +
                        u * (0.096421951642858605f +
                             u * (-0.055912297815331913f +
                                  u * (0.021862938192082522f + u * -0.0040545618713444271f))))));
}

inline double atan_over_t(double u) noexcept {
  // Estrin's scheme in u, u^2, u^4, u^8: a short dependency chain for the 15 coefficients.
  const double u2 = u * u, u4 = u2 * u2, u8 = u4 * u4;
  const double a01 = 0.99999999999712907 + u * -0.33333333285080452;
  const double a23 = 0.19999997583516205 + u * -0.14285657430113127;
  const double a45 = 0.111103464457766 + u * -0.090843582108098439;
  const double a67 = 0.076540616418275753 + u * -0.06507416242194651;
  const double a89 = 0.053937094006981441 + u * -0.04129353007725111;
  const double a1011 = 0.027243001412554979 + u * -0.014317201970664616;
  const double a1213 = 0.0054640837846697994 + u * -0.0013223773467028229;
  const double a14 = 0.00015068856159831517;
  const double b0 = a01 + u2 * a23, b1 = a45 + u2 * a67;
  const double b2 = a89 + u2 * a1011, b3 = a1213 + u2 * a14;
  return (b0 + u4 * b1) + u8 * (b2 + u4 * b3);
}

}  // namespace detail

/// atan2(y, x) [rad] in [-pi, pi] within kFastAtan2MaxError<Scalar> (header comment).
template <typename Scalar>
inline Scalar fast_atan2(Scalar y, Scalar x) noexcept {
  static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                "fast_atan2: float or double");
  const Scalar ax = std::fabs(x), ay = std::fabs(y);
  const bool steep = ay > ax;
  const Scalar t = steep ? ax / ay : ay / ax;  // in [0, 1]; NaN for 0/0, inf/inf or a NaN
  if (!(t <= Scalar(1))) return std::atan2(y, x);
  Scalar r = t * detail::atan_over_t(t * t);
  const Scalar half_pi = Scalar(1.57079632679489661923), pi = Scalar(3.14159265358979323846);
  if (steep) r = half_pi - r;
  if (x < Scalar(0)) r = pi - r;  // x = -0 with y != 0 is steep: pi/2 either way
  return std::copysign(r, y);
}

}  // namespace lpv_tracker
