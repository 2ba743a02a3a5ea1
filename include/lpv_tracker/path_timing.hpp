// Time-parameterisation of an untimed path (docs/design.md section 3.9): the waypoints are
// smoothed into lines and fillet arcs (path_smoothing.hpp), then given a speed profile along
// the arc length s that starts and ends at rest and respects, on every segment k of curvature
// kappa_k and length L_k:
//   speed           v <= v_cap_k = min(speed_factor * max_velocity, max_angular_velocity / |kappa_k|)
//                   (so |omega| = |v kappa| <= max_angular_velocity);
//   acceleration    |dv/dt| <= a_k = min(max_acceleration, max_angular_acceleration / |kappa_k|)
//                   (so |d omega / dt| = |a kappa| <= max_angular_acceleration inside an arc).
// The speed at the join j of segments j-1 and j is the largest that the caps of both and the
// reachable speeds allow: v_0 = v_n = 0, v_j = min(v_cap_{j-1}, v_cap_j,
// sqrt(v_{j-1}^2 + 2 a_{j-1} L_{j-1}), sqrt(v_{j+1}^2 + 2 a_j L_j)) (a forward then a backward
// pass); inside a segment the profile is a trapezoid (or a triangle) of constant accelerations
// +a_k, 0, -a_k between v_j and v_{j+1}, peak min(v_cap_k, sqrt((2 a_k L_k + v_j^2 +
// v_{j+1}^2) / 2)). Evaluated in closed form: s(t) = s_0 + v_0 tau + a tau^2 / 2.
// Not bounded by the profile: jerk (the acceleration steps between phases) and the step of
// omega_r = v kappa where a line meets an arc (|step| <= max_angular_velocity): the command
// limiter's acceleration / jerk limits smooth those.
// speed_factor is the slope hook: slope_speed_factor(theta) = cos(theta) keeps the
// tilt-compensated command v_r0 / cos(theta) of eq. (11) within max_velocity on a slope theta.
// evaluate(t) is noexcept and allocation-free; construction allocates (once per path).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/command_limiter.hpp"
#include "lpv_tracker/path_smoothing.hpp"
#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct PathTimingConfig {
  Scalar max_velocity = Scalar(0.3);      ///< [m/s], > 0
  Scalar max_acceleration = Scalar(0.3);  ///< longitudinal, speeding up and braking [m/s^2], > 0
  Scalar max_angular_velocity = Scalar(1.0);  ///< |omega| [rad/s], > 0
  /// |d omega / dt| inside arcs [rad/s^2], > 0 (+infinity: no bound).
  Scalar max_angular_acceleration = std::numeric_limits<Scalar>::infinity();
  /// Slope hook: multiplies max_velocity, in (0, 1] (slope_speed_factor(theta) for a slope).
  Scalar speed_factor = Scalar(1);
  PathSmoothingConfig<Scalar> smoothing{};  ///< max_curvature (fillet radius) and tolerances

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto need = [](bool ok, const std::string& field, const char* why) {
      if (!ok) throw std::invalid_argument("PathTimingConfig." + field + ": " + why);
    };
    need(is_finite(max_velocity) && max_velocity > Scalar(0), "max_velocity",
         "must be finite and > 0 [m/s]");
    need(is_finite(max_acceleration) && max_acceleration > Scalar(0), "max_acceleration",
         "must be finite and > 0 [m/s^2]");
    need(is_finite(max_angular_velocity) && max_angular_velocity > Scalar(0),
         "max_angular_velocity", "must be finite and > 0 [rad/s]");
    need(max_angular_acceleration > Scalar(0), "max_angular_acceleration",
         "must be > 0 [rad/s^2] (+infinity: no bound)");
    need(is_finite(speed_factor) && speed_factor > Scalar(0) && !(speed_factor > Scalar(1)),
         "speed_factor", "must be in (0, 1]");
    smoothing.validate();
  }
};

/// The slope hook's factor for a slope of pitch theta [rad] (|theta| < pi/2): cos(theta), the
/// ground speed whose tilt-compensated command (eq. 11) is max_velocity.
template <typename Scalar = double>
Scalar slope_speed_factor(const Scalar& theta) noexcept {
  using std::abs;
  using std::cos;
  if (!is_finite(theta) || !(abs(theta) < pi<Scalar>() / Scalar(2))) return Scalar(1);
  return cos(theta);
}

/// The timing limits of a command limiter's limits (command_limiter.hpp): each of `base`'s
/// limits, tightened to `fraction` of the command limit where that is on (the controller keeps
/// fraction's complement for its feedback). fraction in (0, 1].
template <typename Scalar = double>
PathTimingConfig<Scalar> path_timing_within(const CommandLimits<Scalar>& limits,
                                            PathTimingConfig<Scalar> base,
                                            const Scalar& fraction) {
  using std::abs;
  if (!is_finite(fraction) || !(fraction > Scalar(0)) || fraction > Scalar(1))
    throw std::invalid_argument("path_timing_within: fraction must be in (0, 1]");
  limits.validate();
  const auto tighten = [&fraction](Scalar& value, bool on, const Scalar& hi, const Scalar& lo) {
    if (on) value = std::min(value, fraction * std::min(abs(hi), abs(lo)));
  };
  const AxisLimits<Scalar>& v = limits.linear;
  const AxisLimits<Scalar>& w = limits.angular;
  // forwards only: min_velocity (reversing) does not bound the path
  tighten(base.max_velocity, v.has_velocity_limits, v.max_velocity, v.max_velocity);
  tighten(base.max_acceleration, v.has_acceleration_limits, v.max_acceleration,
          v.min_acceleration);
  tighten(base.max_angular_velocity, w.has_velocity_limits, w.max_velocity,
          w.min_velocity < Scalar(0) ? w.min_velocity : w.max_velocity);
  tighten(base.max_angular_acceleration, w.has_acceleration_limits, w.max_acceleration,
          w.min_acceleration);
  return base;
}

/// Speed, acceleration and arc length of a TimedPath at one time.
template <typename Scalar = double>
struct PathProfileSample {
  Scalar s = Scalar(0);  ///< arc length [m]
  Scalar v = Scalar(0);  ///< speed [m/s]
  Scalar a = Scalar(0);  ///< acceleration [m/s^2]
};

template <typename Scalar = double>
class TimedPath {
 public:
  /// Validates (std::invalid_argument: "PathTimingConfig.<field>: ..." or smooth_path's
  /// "path: poses[i]...: ...") and builds the geometry and the profile.
  TimedPath(const std::vector<Waypoint<Scalar>>& poses, const PathTimingConfig<Scalar>& config)
      : config_((config.validate(), config)),
        smoothed_(smooth_path(poses, config_.smoothing)),
        geometry_(geometry_config(smoothed_)) {
    build_profile();
  }

  /// The reference at t [s] after the start: the start pose at rest for t <= 0 (and a
  /// non-finite t), the end pose at rest with finished = true for t >= duration().
  ReferenceSample<Scalar> evaluate(const Scalar& t) const noexcept {
    const PathProfileSample<Scalar> p = profile(t);
    ReferenceSample<Scalar> r = geometry_.at_arc_length(p.s, p.v);
    r.finished = is_finite(t) && !(t < duration_);
    return r;
  }

  /// Arc length, speed and acceleration at t [s] (clamped to the start and the end).
  PathProfileSample<Scalar> profile(const Scalar& t) const noexcept {
    if (!is_finite(t) || !(t > Scalar(0))) return {};
    if (!(t < duration_)) return {length(), Scalar(0), Scalar(0)};
    auto it = std::upper_bound(phases_.begin(), phases_.end(), t,
                               [](const Scalar& tt, const Phase& ph) { return tt < ph.t0; });
    const Phase& ph = *(it == phases_.begin() ? it : it - 1);
    const Scalar tau = std::min(t - ph.t0, ph.duration);
    PathProfileSample<Scalar> p;
    p.v = std::max(Scalar(0), ph.v0 + ph.a * tau);
    p.s = std::min(length(), ph.s0 + ph.v0 * tau + ph.a * tau * tau / Scalar(2));
    p.a = ph.a;
    return p;
  }

  Scalar duration() const noexcept { return duration_; }          ///< [s]
  Scalar length() const noexcept { return geometry_.length(); }   ///< [m]
  const SmoothedPath<Scalar>& smoothed() const noexcept { return smoothed_; }
  /// The geometry (lines and arcs; its speeds are placeholders, use evaluate()).
  const ReferenceTrajectory<Scalar>& geometry() const noexcept { return geometry_; }
  const PathTimingConfig<Scalar>& config() const noexcept { return config_; }
  /// Speed cap v_cap_k and acceleration bound a_k of segment k [m/s, m/s^2].
  Scalar speed_cap(std::size_t k) const { return cap_.at(k); }
  Scalar acceleration_bound(std::size_t k) const { return acc_.at(k); }
  /// Speed at the start of segment k (k = size: the end, 0) [m/s].
  Scalar join_speed(std::size_t k) const { return join_.at(k); }

 private:
  struct Phase {
    Scalar t0;        // start [s]
    Scalar s0;        // arc length at t0 [m]
    Scalar v0;        // speed at t0 [m/s]
    Scalar a;         // constant acceleration [m/s^2]
    Scalar duration;  // [s]
  };

  static ReferenceTrajectoryConfig<Scalar> geometry_config(const SmoothedPath<Scalar>& p) {
    ReferenceTrajectoryConfig<Scalar> c;
    c.start = p.start;
    c.segments = p.segments;
    c.speed_transition_time = Scalar(0);  // geometry only
    return c;
  }

  void build_profile() {
    using std::abs;
    using std::sqrt;
    const auto& segs = smoothed_.segments;
    const std::size_t n = segs.size();
    const Scalar v_max = config_.speed_factor * config_.max_velocity;
    cap_.resize(n);
    acc_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Scalar kappa = abs(segs[k].curvature());
      cap_[k] = kappa > Scalar(0) ? std::min(v_max, config_.max_angular_velocity / kappa) : v_max;
      acc_[k] = kappa > Scalar(0)
                    ? std::min(config_.max_acceleration, config_.max_angular_acceleration / kappa)
                    : config_.max_acceleration;
    }
    join_.assign(n + 1, Scalar(0));
    for (std::size_t j = 1; j < n; ++j) join_[j] = std::min(cap_[j - 1], cap_[j]);
    for (std::size_t j = 1; j < n; ++j)  // forward: reachable from the start
      join_[j] = std::min(join_[j], sqrt(join_[j - 1] * join_[j - 1] +
                                         Scalar(2) * acc_[j - 1] * segs[j - 1].path_length()));
    for (std::size_t j = n - 1; j >= 1; --j)  // backward: can still stop at the end
      join_[j] = std::min(join_[j], sqrt(join_[j + 1] * join_[j + 1] +
                                         Scalar(2) * acc_[j] * segs[j].path_length()));
    Scalar t = Scalar(0), s = Scalar(0);
    for (std::size_t k = 0; k < n; ++k) {
      const Scalar L = segs[k].path_length(), a = acc_[k];
      const Scalar v0 = join_[k], v1 = join_[k + 1];
      const Scalar peak =
          std::max(std::max(v0, v1),
                   std::min(cap_[k], sqrt((Scalar(2) * a * L + v0 * v0 + v1 * v1) / Scalar(2))));
      const Scalar up = (peak - v0) / a, down = (peak - v1) / a;
      const Scalar s_up = (peak * peak - v0 * v0) / (Scalar(2) * a);
      const Scalar s_down = (peak * peak - v1 * v1) / (Scalar(2) * a);
      const Scalar cruise = std::max(Scalar(0), L - s_up - s_down);
      add_phase(t, s, v0, a, up);
      add_phase(t, s, peak, Scalar(0), cruise / peak);
      add_phase(t, s, peak, -a, down);
      s = geometry_.segment_start_arc_length(k) + L;  // no drift across segments
    }
    duration_ = t;
  }

  void add_phase(Scalar& t, Scalar& s, const Scalar& v0, const Scalar& a, const Scalar& dt) {
    if (!(dt > Scalar(0))) return;
    phases_.push_back(Phase{t, s, v0, a, dt});
    t += dt;
    s += v0 * dt + a * dt * dt / Scalar(2);
  }

  PathTimingConfig<Scalar> config_;
  SmoothedPath<Scalar> smoothed_;
  ReferenceTrajectory<Scalar> geometry_;
  std::vector<Scalar> cap_, acc_, join_;
  std::vector<Phase> phases_;
  Scalar duration_ = Scalar(0);
};

}  // namespace lpv_tracker
