// Status of one control step, as a small typed flag set: the controller's front end and law
// (tracking_controller.hpp) set invalid_input / parameter_clamped / tilt_clamped, the command
// limiter (command_limiter.hpp) the *_limited flags. bits() is the bit mask that
// lpv_tracker/TrackingStatus.status and trace.csv's `status` column carry; the values are fixed:
//   1 invalid_input, 2 parameter_clamped, 4 tilt_clamped,
//   8 velocity_limited, 16 acceleration_limited, 32 jerk_limited.
// Estimator steps report one EstimatorStatus (pitch_estimator.hpp), a scoped enum too.
#pragma once

#include <cstdint>
#include <string>

namespace lpv_tracker {

enum class ControlFlag : std::uint32_t {
  invalid_input = 1u << 0,         ///< a non-finite input (or output): zero command
  parameter_clamped = 1u << 1,     ///< the scheduling parameter was outside [p_min, p_max]
  tilt_clamped = 1u << 2,          ///< |theta_hat| exceeded max_tilt, eq. (11)
  velocity_limited = 1u << 3,      ///< v or omega scaled to its velocity limit
  acceleration_limited = 1u << 4,  ///< the change of v or omega held to its acceleration limit
  jerk_limited = 1u << 5,          ///< the change of acceleration held to its jerk limit
};

/// Every flag, in bit order (for to_string and tests).
constexpr ControlFlag kAllControlFlags[] = {
    ControlFlag::invalid_input,    ControlFlag::parameter_clamped,
    ControlFlag::tilt_clamped,     ControlFlag::velocity_limited,
    ControlFlag::acceleration_limited, ControlFlag::jerk_limited};

inline const char* to_string(ControlFlag f) noexcept {
  switch (f) {
    case ControlFlag::invalid_input:
      return "invalid_input";
    case ControlFlag::parameter_clamped:
      return "parameter_clamped";
    case ControlFlag::tilt_clamped:
      return "tilt_clamped";
    case ControlFlag::velocity_limited:
      return "velocity_limited";
    case ControlFlag::acceleration_limited:
      return "acceleration_limited";
    case ControlFlag::jerk_limited:
      return "jerk_limited";
  }
  return "unknown";
}

/// A set of ControlFlag; empty = ok. Plain value, noexcept, no allocation.
class ControlFlags {
 public:
  constexpr ControlFlags() noexcept = default;
  constexpr ControlFlags(ControlFlag f) noexcept  // NOLINT: a flag is a one-flag set
      : bits_(static_cast<std::uint32_t>(f)) {}

  constexpr bool has(ControlFlag f) const noexcept {
    return (bits_ & static_cast<std::uint32_t>(f)) != 0u;
  }
  constexpr bool empty() const noexcept { return bits_ == 0u; }
  constexpr std::uint32_t bits() const noexcept { return bits_; }
  /// Sets the flag (on) or clears it (!on).
  constexpr void set(ControlFlag f, bool on = true) noexcept {
    const auto bit = static_cast<std::uint32_t>(f);
    bits_ = on ? (bits_ | bit) : (bits_ & ~bit);
  }
  constexpr ControlFlags& operator|=(ControlFlags o) noexcept {
    bits_ |= o.bits_;
    return *this;
  }
  friend constexpr ControlFlags operator|(ControlFlags a, ControlFlags b) noexcept {
    return a |= b;
  }
  friend constexpr bool operator==(ControlFlags a, ControlFlags b) noexcept {
    return a.bits_ == b.bits_;
  }
  friend constexpr bool operator!=(ControlFlags a, ControlFlags b) noexcept { return !(a == b); }

 private:
  std::uint32_t bits_ = 0u;
};

/// "ok", or the flags' names joined by '|' in bit order (e.g. "parameter_clamped|tilt_clamped").
inline std::string to_string(ControlFlags flags) {
  if (flags.empty()) return "ok";
  std::string s;
  for (ControlFlag f : kAllControlFlags)
    if (flags.has(f)) s += (s.empty() ? "" : "|") + std::string(to_string(f));
  return s;
}

}  // namespace lpv_tracker
