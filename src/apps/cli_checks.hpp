// Command-line number checks of lpv_sim and lpv_calibrate (CLI11): every floating option must
// be a finite number in its documented range (docs/tools.md). CLI11's own Range and
// PositiveNumber let NaN through (every comparison with NaN is false).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>

namespace lpv_tracker {
namespace apps {

struct OptionRange {
  double lo;
  double hi;
};

inline constexpr OptionRange kKalmanQ{1e-12, 1e6};   ///< --kalman-q, --initial-q [-]
inline constexpr OptionRange kKalmanR{1e-12, 1e2};   ///< --kalman-r, --initial-r [rad^2]
inline constexpr double kMaxInnovationGate = 1e6;    ///< --innovation-gate on nu^2 / S [-]
inline constexpr double kMaxSkip = 1e6;              ///< lpv_calibrate --skip [s]

/// A CLI11 check: the value parses as a finite double in [lo, hi]. CLI11 prefixes the message
/// with the option's name ("--duration: must be a finite number in [...], got nan").
inline CLI::Validator finite_in(double lo, double hi) {
  char desc[96];
  std::snprintf(desc, sizeof desc, "FINITE in [%g, %g]", lo, hi);
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v)) return "must be a number, got " + text;
        char buf[128];
        std::snprintf(buf, sizeof buf, "must be a finite number in [%g, %g], got ", lo, hi);
        if (!std::isfinite(v) || v < lo || v > hi) return buf + text;
        return std::string();
      },
      desc);
}

}  // namespace apps
}  // namespace lpv_tracker
