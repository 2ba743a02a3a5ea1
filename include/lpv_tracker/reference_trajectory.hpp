// Time-parameterised reference trajectories built from straight lines and circular arcs, each
// with its own base feedforward ground speed v_r0 [m/s]. Speed changes between consecutive
// segments are smoothstep ramps in time of duration speed_transition_time, centred (in time) on
// the segment join, so v_r0(t) and its derivative are continuous. The path geometry is exactly
// the segments' geometry; evaluate(t) is closed form (no integration, no drift), noexcept and
// allocation-free.
//
// Speed ramp from v_a to v_b over [0, T]:  u = tau / T,  sigma(u) = 3u^2 - 2u^3,
//   v(tau) = v_a + (v_b - v_a) sigma(u),  s(tau) = v_a tau + (v_b - v_a) T (u^3 - u^4 / 2).
// The first half of a ramp lies on the earlier segment, the second half on the later one.
// With start_stop_time > 0 the reference also starts from rest and ends at rest with the same
// smoothstep (0 -> v_r0 of the first segment over start_stop_time, covering v_r0 T / 2 of it, and
// the last segment's v_r0 -> 0 over its end); start_stop_time = 0 keeps the paper's step start
// and step stop.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

enum class SegmentKind { line, arc };

/// One path segment. Build with Segment::line(...) or Segment::arc(...).
template <typename Scalar = double>
struct Segment {
  SegmentKind kind = SegmentKind::line;
  Scalar length = Scalar(1);  ///< line length [m] (line only)
  Scalar radius = Scalar(1);  ///< arc radius [m] (arc only)
  Scalar turn = Scalar(0);    ///< signed arc turn angle [rad], positive = left (arc only)
  Scalar v_r0 = Scalar(0.3);  ///< base feedforward ground speed on this segment [m/s]

  static Segment line(const Scalar& length_m, const Scalar& v_r0_mps) {
    Segment s;
    s.kind = SegmentKind::line;
    s.length = length_m;
    s.v_r0 = v_r0_mps;
    return s;
  }
  static Segment arc(const Scalar& radius_m, const Scalar& turn_rad, const Scalar& v_r0_mps) {
    Segment s;
    s.kind = SegmentKind::arc;
    s.radius = radius_m;
    s.turn = turn_rad;
    s.v_r0 = v_r0_mps;
    return s;
  }
  /// Path length [m].
  Scalar path_length() const noexcept {
    using std::abs;
    return kind == SegmentKind::line ? length : radius * abs(turn);
  }
  /// Signed curvature [1/m], positive = turning left.
  Scalar curvature() const noexcept {
    if (kind == SegmentKind::line) return Scalar(0);
    return turn > Scalar(0) ? Scalar(1) / radius : Scalar(-1) / radius;
  }
};

template <typename Scalar = double>
struct ReferenceTrajectoryConfig {
  Pose2<Scalar> start{};                     ///< start pose [m, m, rad]
  std::vector<Segment<Scalar>> segments;     ///< at least one
  Scalar speed_transition_time = Scalar(1);  ///< duration of each speed ramp [s], >= 0 (0 = step)
  /// Duration of the ramps from rest at the start and to rest at the end [s], >= 0 (0 = the
  /// paper's steps: v_r0 jumps at t = 0 and drops to 0 at the end).
  Scalar start_stop_time = Scalar(0);

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    using std::abs;
    auto bad = [](const std::string& field, const std::string& why) {
      throw std::invalid_argument("ReferenceTrajectoryConfig." + field + ": " + why);
    };
    if (!is_finite(start.x) || !is_finite(start.y) || !is_finite(start.psi))
      bad("start", "must be finite");
    if (segments.empty()) bad("segments", "must contain at least one segment");
    if (!is_finite(speed_transition_time) || speed_transition_time < Scalar(0))
      bad("speed_transition_time", "must be finite and >= 0 [s]");
    if (!is_finite(start_stop_time) || start_stop_time < Scalar(0))
      bad("start_stop_time", "must be finite and >= 0 [s]");
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const auto& s = segments[i];
      const std::string f = "segments[" + std::to_string(i) + "]";
      if (!is_finite(s.v_r0) || s.v_r0 <= Scalar(0))
        bad(f + ".v_r0", "must be finite and > 0 [m/s]");
      if (s.kind == SegmentKind::line) {
        if (!is_finite(s.length) || s.length <= Scalar(0))
          bad(f + ".length", "must be finite and > 0 [m]");
      } else {
        if (!is_finite(s.radius) || s.radius <= Scalar(0))
          bad(f + ".radius", "must be finite and > 0 [m]");
        if (!is_finite(s.turn) || s.turn == Scalar(0))
          bad(f + ".turn", "must be finite and non-zero [rad]");
      }
    }
  }
};

template <typename Scalar = double>
class ReferenceTrajectory {
 public:
  /// Validates the config (std::invalid_argument) and precomputes segment start poses and the
  /// speed phases. Also throws if a segment is too short to hold its speed ramps.
  explicit ReferenceTrajectory(ReferenceTrajectoryConfig<Scalar> config)
      : config_(std::move(config)) {
    config_.validate();
    build();
  }

  /// The reference at time t [s] (t = 0 is the start). t < 0 or non-finite gives the start
  /// sample; t >= duration() gives the end pose with v_r0 = omega_r = 0 and finished = true.
  ReferenceSample<Scalar> evaluate(const Scalar& t) const noexcept {
    if (!is_finite(t) || t <= Scalar(0)) return at_arc_length(Scalar(0), phases_.front().v_a);
    if (t >= duration_) {
      ReferenceSample<Scalar> r = at_arc_length(length_, Scalar(0));
      r.finished = true;
      return r;
    }
    // Last phase whose start time is <= t.
    auto it = std::upper_bound(phases_.begin(), phases_.end(), t,
                               [](const Scalar& tt, const Phase& p) { return tt < p.t0; });
    const Phase& ph = *(it == phases_.begin() ? it : it - 1);
    const Scalar tau = t - ph.t0;
    Scalar s = ph.s0;
    Scalar v = ph.v_a;
    if (ph.ramp) {
      const Scalar u = std::min(tau / ph.duration, Scalar(1));
      const Scalar dv = ph.v_b - ph.v_a;
      s += ph.v_a * tau + dv * ph.duration * (u * u * u - u * u * u * u / Scalar(2));
      v += dv * u * u * (Scalar(3) - Scalar(2) * u);
    } else {
      s += ph.v_a * tau;
    }
    return at_arc_length(std::min(s, length_), v);
  }

  /// Geometry at arc length s [m] (clamped into [0, length()]) with speed v_r0 [m/s].
  ReferenceSample<Scalar> at_arc_length(const Scalar& s_in, const Scalar& v_r0) const noexcept {
    using std::cos;
    using std::sin;
    const Scalar s = std::max(Scalar(0), std::min(s_in, length_));
    auto it = std::upper_bound(seg_s0_.begin(), seg_s0_.end(), s);
    std::size_t k = static_cast<std::size_t>((it - seg_s0_.begin())) - 1;
    if (k >= seg_s0_.size()) k = seg_s0_.size() - 1;
    const Segment<Scalar>& seg = config_.segments[k];
    const Pose2<Scalar>& p0 = seg_start_[k];
    const Scalar sigma = std::min(s - seg_s0_[k], seg.path_length());
    const Scalar kappa = seg.curvature();
    const Scalar half = kappa * sigma / Scalar(2);
    const Scalar chord = sigma * sinc(half);  // exact chord of an arc (= sigma on a line)
    ReferenceSample<Scalar> r;
    r.x = p0.x + chord * cos(p0.psi + half);
    r.y = p0.y + chord * sin(p0.psi + half);
    r.psi = wrap_angle(p0.psi + kappa * sigma);
    r.v_r0 = v_r0;
    r.curvature = kappa;
    r.omega_r = v_r0 * kappa;
    r.s = s;
    r.segment = k;
    r.finished = false;
    return r;
  }

  /// Samples at t = 0, dt, 2 dt, ... and at duration() (for plotting; allocates).
  std::vector<ReferenceSample<Scalar>> sample(const Scalar& dt) const {
    if (!is_finite(dt) || dt <= Scalar(0))
      throw std::invalid_argument("ReferenceTrajectory::sample: dt must be finite and > 0 [s]");
    std::vector<ReferenceSample<Scalar>> out;
    for (std::size_t i = 0;; ++i) {
      const Scalar t = Scalar(static_cast<double>(i)) * dt;
      if (t >= duration_) break;
      out.push_back(evaluate(t));
    }
    ReferenceSample<Scalar> last = at_arc_length(length_, config_.segments.back().v_r0);
    out.push_back(last);
    return out;
  }

  Scalar duration() const noexcept { return duration_; }  ///< total time [s]
  Scalar length() const noexcept { return length_; }      ///< total path length [m]
  std::size_t size() const noexcept { return config_.segments.size(); }
  const ReferenceTrajectoryConfig<Scalar>& config() const noexcept { return config_; }
  /// Start pose of segment i.
  const Pose2<Scalar>& segment_start(std::size_t i) const { return seg_start_.at(i); }
  /// Arc length [m] at the start of segment i.
  Scalar segment_start_arc_length(std::size_t i) const { return seg_s0_.at(i); }
  /// Time [s] at which the reference crosses the start of segment i (mid-ramp for i > 0).
  Scalar segment_start_time(std::size_t i) const { return seg_t0_.at(i); }
  /// Time [s] at which v_r0 reaches the first segment's speed (start_stop_time; 0 for a step).
  Scalar start_ramp_end() const noexcept { return config_.start_stop_time; }
  /// Time [s] at which v_r0 starts falling to 0 (duration() - start_stop_time).
  Scalar stop_ramp_start() const noexcept { return duration_ - config_.start_stop_time; }

 private:
  struct Phase {
    Scalar t0;        // start time [s]
    Scalar s0;        // arc length at t0 [m]
    Scalar duration;  // [s]
    Scalar v_a;       // speed at start [m/s]
    Scalar v_b;       // speed at end [m/s]
    bool ramp;
  };

  void build() {
    using std::cos;
    using std::sin;
    const auto& segs = config_.segments;
    const std::size_t n = segs.size();
    const Scalar T = config_.speed_transition_time;
    const Scalar T_ss = config_.start_stop_time;
    // Geometry: chain exact segment end poses.
    Pose2<Scalar> p = config_.start;
    p.psi = wrap_angle(p.psi);
    Scalar s = Scalar(0);
    for (std::size_t k = 0; k < n; ++k) {
      seg_start_.push_back(p);
      seg_s0_.push_back(s);
      const Scalar len = segs[k].path_length();
      const Scalar half = segs[k].curvature() * len / Scalar(2);
      const Scalar chord = len * sinc(half);
      p = Pose2<Scalar>{p.x + chord * cos(p.psi + half), p.y + chord * sin(p.psi + half),
                        wrap_angle(p.psi + Scalar(2) * half)};
      s += len;
    }
    length_ = s;
    // Distance covered by ramp j (between segments j and j+1) before and after the join.
    std::vector<Scalar> before(n, Scalar(0)), after(n, Scalar(0));
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const Scalar va = segs[j].v_r0;
      const Scalar dv = segs[j + 1].v_r0 - va;
      before[j] = T * (va / Scalar(2) + dv * Scalar(3) / Scalar(32));  // s(T/2)
      after[j] = T * (va + dv / Scalar(2)) - before[j];
    }
    // The start and stop ramps cover v_r0 T_ss / 2 of the first and the last segment.
    const Scalar start_run = segs.front().v_r0 * T_ss / Scalar(2);
    const Scalar stop_run = segs.back().v_r0 * T_ss / Scalar(2);
    Scalar t = Scalar(0);
    if (T_ss > Scalar(0)) {
      phases_.push_back(Phase{t, Scalar(0), T_ss, Scalar(0), segs.front().v_r0, true});
      t += T_ss;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const Scalar in = k > 0 ? after[k - 1] : start_run;
      const Scalar out = k + 1 < n ? before[k] : stop_run;
      const Scalar cruise = segs[k].path_length() - in - out;
      if (cruise < Scalar(0))
        throw std::invalid_argument("ReferenceTrajectoryConfig.segments[" + std::to_string(k) +
                                    "]: too short for its speed ramps (speed_transition_time, "
                                    "start_stop_time)");
      if (k > 0)
        seg_t0_.push_back(t - T / Scalar(2));
      else
        seg_t0_.push_back(Scalar(0));
      phases_.push_back(
          Phase{t, seg_s0_[k] + in, cruise / segs[k].v_r0, segs[k].v_r0, segs[k].v_r0, false});
      t += cruise / segs[k].v_r0;
      if (k + 1 < n && T > Scalar(0)) {
        phases_.push_back(Phase{t, seg_s0_[k] + segs[k].path_length() - out, T, segs[k].v_r0,
                                segs[k + 1].v_r0, true});
        t += T;
      }
    }
    if (T_ss > Scalar(0)) {
      phases_.push_back(Phase{t, length_ - stop_run, T_ss, segs.back().v_r0, Scalar(0), true});
      t += T_ss;
    }
    duration_ = t;
  }

  ReferenceTrajectoryConfig<Scalar> config_;
  std::vector<Pose2<Scalar>> seg_start_;
  std::vector<Scalar> seg_s0_;
  std::vector<Scalar> seg_t0_;
  std::vector<Phase> phases_;
  Scalar length_ = Scalar(0);
  Scalar duration_ = Scalar(0);
};

}  // namespace lpv_tracker
