// Filter consistency figures (Bar-Shalom, Li & Kirubarajan 2001, section 5.4): the normalised
// innovation squared NIS = nu^2 / S (chi-square, 1 dof, white over time when the filter's model
// is right) and the normalised estimation error squared NEES = e^T P^-1 e (chi-square, 2 dof),
// with the two-sided chi-square bounds of their averages. Eigen + std only, double precision
// (these are evaluation figures, not part of the templated filter maths).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace calibration {

/// Regularised lower incomplete gamma function P(a, x), a > 0, x >= 0 (series for x < a + 1,
/// Lentz continued fraction for Q = 1 - P otherwise).
inline double regularized_gamma_p(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0) || !std::isfinite(a))
    throw std::invalid_argument("regularized_gamma_p: needs a > 0 and x >= 0");
  if (x == 0.0) return 0.0;
  if (!std::isfinite(x)) return 1.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  constexpr double kEps = 1e-15;
  constexpr int kMaxIter = 1000000;
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < kMaxIter; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::fabs(term) < std::fabs(sum) * kEps) break;
    }
    return std::min(1.0, sum * std::exp(log_prefix));
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int n = 1; n < kMaxIter; ++n) {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < kEps) break;
  }
  return std::max(0.0, 1.0 - std::exp(log_prefix) * h);
}

/// Chi-square CDF with `dof` > 0 degrees of freedom.
inline double chi_square_cdf(double x, double dof) {
  return x <= 0.0 ? 0.0 : regularized_gamma_p(dof / 2.0, x / 2.0);
}

/// Chi-square quantile: the x with chi_square_cdf(x, dof) = p, p in (0, 1) (bisection to
/// ~1e-12 relative).
inline double chi_square_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0))
    throw std::invalid_argument("chi_square_quantile: p must be in (0, 1)");
  if (!(dof > 0.0) || !std::isfinite(dof))
    throw std::invalid_argument("chi_square_quantile: dof must be finite and > 0");
  double lo = 0.0, hi = std::max(1.0, dof);
  while (chi_square_cdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Two-sided bounds of an average of chi-square figures.
struct ChiSquareBounds {
  double lower = 0.0;
  double upper = 0.0;
  bool contains(double value) const noexcept { return value >= lower && value <= upper; }
};

/// Bounds at `confidence` (e.g. 0.95) of the mean of `count` independent chi-square(dof)
/// figures: count * mean ~ chi-square(count * dof), so [q(a/2), q(1 - a/2)] / count.
inline ChiSquareBounds average_chi_square_bounds(double dof, std::size_t count,
                                                 double confidence = 0.95) {
  if (count == 0) throw std::invalid_argument("average_chi_square_bounds: count must be > 0");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("average_chi_square_bounds: confidence must be in (0, 1)");
  const double alpha = 1.0 - confidence;
  const double n = static_cast<double>(count);
  return {chi_square_quantile(alpha / 2.0, dof * n) / n,
          chi_square_quantile(1.0 - alpha / 2.0, dof * n) / n};
}

/// NIS of one scalar innovation nu [rad] with variance S [rad^2] > 0.
inline double nis(double innovation, double innovation_variance) noexcept {
  return innovation * innovation / innovation_variance;
}

/// NEES of the (pitch, bias) error e = x_true - x_hat with the filter's covariance P.
inline double nees(const Vector2<double>& error, const Matrix2<double>& P) noexcept {
  const double det = P(0, 0) * P(1, 1) - P(0, 1) * P(1, 0);
  if (!(det > 0.0)) return std::numeric_limits<double>::infinity();
  // e^T P^-1 e with the 2x2 inverse written out.
  const double e0 = error(0), e1 = error(1);
  return (P(1, 1) * e0 * e0 - (P(0, 1) + P(1, 0)) * e0 * e1 + P(0, 0) * e1 * e1) / det;
}

}  // namespace calibration
}  // namespace lpv_tracker
