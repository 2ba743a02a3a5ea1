#include "lpv_tracker/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace lpv_tracker {
namespace sim {

namespace {
double rms(double sum_sq, std::size_t n) {
  return n ? std::sqrt(sum_sq / double(n)) : 0.0;
}

double sq(double d) {
  return d * d;
}

/// Rows of `span` [s] at the control period dt [s], rounded up (the hold of a settling search).
std::size_t hold_rows(double span, double dt) {
  return std::size_t(std::ceil(span / dt));
}

void add_row(MetricsAccumulator::Sums& s, const TraceRow& r, double slope_threshold) noexcept {
  ++s.n;
  s.s1 += r.e1 * r.e1;
  s.s2 += r.e2 * r.e2;
  s.s3 += r.e3 * r.e3;
  s.max_e1 = std::max(s.max_e1, std::abs(r.e1));
  s.max_e2 = std::max(s.max_e2, std::abs(r.e2));
  s.max_e3 = std::max(s.max_e3, std::abs(r.e3));
  if (r.v_r0 > 0) {
    s.sgs_moving += sq(r.ground_speed - r.v_r0);
    ++s.n_moving;
    if (std::abs(r.theta_true) > slope_threshold) {
      s.sgs_slope += sq(r.ground_speed - r.v_r0);
      ++s.n_slope;
    }
  }
  s.sp += sq(r.theta_hat - r.theta_true);
  s.skf += sq(r.theta_kf - r.theta_true);
  s.sincl += sq(r.theta_incl - r.theta_true);
  s.sacc += sq(r.theta_accel - r.theta_true);
  s.sgyr += sq(r.theta_gyro - r.theta_true);
  s.sroll += sq(r.roll_incl - r.roll_true);
  s.max_kf = std::max(s.max_kf, std::abs(r.theta_kf - r.theta_true));
  s.max_incl = std::max(s.max_incl, std::abs(r.theta_incl - r.theta_true));
  s.n_outside += r.outside_polytope ? 1 : 0;
  s.n_slip += r.incl_slip ? 1 : 0;
}

PhaseMetrics phase_metrics(const MetricsAccumulator::Sums& s, double dt) {
  PhaseMetrics m;
  m.duration_s = double(s.n) * dt;
  m.rms_e1 = rms(s.s1, s.n);
  m.rms_e2 = rms(s.s2, s.n);
  m.rms_e3 = rms(s.s3, s.n);
  m.max_abs_e1 = s.max_e1;
  m.max_abs_e2 = s.max_e2;
  m.max_abs_e3 = s.max_e3;
  if (s.n_moving) m.ground_speed_rms_error = rms(s.sgs_moving, s.n_moving);
  m.pitch_rmse = rms(s.sp, s.n);
  m.pitch_rmse_kf = rms(s.skf, s.n);
  m.pitch_rmse_incl = rms(s.sincl, s.n);
  m.pitch_rmse_accel = rms(s.sacc, s.n);
  m.pitch_rmse_gyro = rms(s.sgyr, s.n);
  m.max_abs_pitch_error_kf = s.max_kf;
  m.time_outside_polytope = double(s.n_outside) * dt;
  return m;
}
}  // namespace

void MetricsAccumulator::HoldSearch::add(bool holds, double t) noexcept {
  if (found) return;
  if (!holds) {
    run = 0;
    return;
  }
  if (run == 0) run_start = t;
  if (++run > hold) found = run_start;
}

MetricsAccumulator::MetricsAccumulator(MetricsOptions options) : o_(std::move(options)) {
  stop_settling_.hold = hold_rows(o_.stop_settle_hold, o_.control_dt);
  recovery_.hold = hold_rows(o_.recovery_hold, o_.control_dt);
  reconvergence_.hold = hold_rows(o_.reconvergence_hold, o_.control_dt);
}

void MetricsAccumulator::add(const TraceRow& r) noexcept {
  ++n_all_;
  // With the phases, the whole-run metrics cover the reference's span only.
  if (!o_.phases || r.t < o_.phases->reference_end - 1e-9) add_row(run_, r, o_.slope_threshold);
  if (o_.phases) {
    const RunPhase p = o_.phases->at(r.t);
    add_row(phase_[std::size_t(p)], r, o_.slope_threshold);
    if (p == RunPhase::stop) {
      stop_overshoot_ = std::max(stop_overshoot_, std::abs(r.e1));
      stop_final_error_ = std::hypot(r.e1, r.e2);
    }
    // Stop settling: from the reference end until |(e1, e2)| < stop_settle_tol holds.
    if (r.t >= o_.phases->reference_end - 1e-9)
      stop_settling_.add(std::hypot(r.e1, r.e2) < o_.stop_settle_tol, r.t);
  }
  // Recovery: from the first row after the first push_active run until the errors stay within
  // the tolerances.
  if (push_state_ == 0 && r.push_active) push_state_ = 1;
  if (push_state_ == 1 && !r.push_active) {
    push_state_ = 2;
    push_end_ = r.t;
  }
  if (push_state_ == 2)
    recovery_.add(std::abs(r.e1) < o_.recovery_position_tol &&
                      std::abs(r.e2) < o_.recovery_position_tol &&
                      std::abs(r.e3) < o_.recovery_heading_tol,
                  r.t);
  // Pitch re-convergence: from the event on until the Kalman pitch error stays within the
  // tolerance.
  if (o_.pitch_event_time && r.t >= *o_.pitch_event_time - 1e-9)
    reconvergence_.add(std::abs(r.theta_kf - r.theta_true) < o_.reconvergence_pitch_tol, r.t);
}

Metrics MetricsAccumulator::finish() const {
  if (n_all_ == 0) throw std::invalid_argument("run metrics: no rows");
  const double dt = o_.control_dt;
  const Sums& s = run_;
  Metrics m;
  m.duration_s = double(n_all_) * dt;
  m.metric_span_s = double(s.n) * dt;
  m.rms_e1 = rms(s.s1, s.n);
  m.rms_e2 = rms(s.s2, s.n);
  m.rms_e3 = rms(s.s3, s.n);
  m.max_abs_e2 = s.max_e2;
  m.pitch_rmse = rms(s.sp, s.n);
  m.pitch_rmse_kf = rms(s.skf, s.n);
  m.pitch_rmse_accel = rms(s.sacc, s.n);
  m.pitch_rmse_gyro = rms(s.sgyr, s.n);
  m.max_abs_pitch_error_kf = s.max_kf;
  m.pitch_rmse_incl = rms(s.sincl, s.n);
  m.roll_rmse_incl = rms(s.sroll, s.n);
  m.max_abs_pitch_error_incl = s.max_incl;
  m.incl_slip_time = double(s.n_slip) * dt;
  if (s.n_slope) m.ground_speed_rms_error = rms(s.sgs_slope, s.n_slope);
  m.time_outside_polytope = double(s.n_outside) * dt;

  if (o_.phases) {
    for (std::size_t i = 0; i < kRunPhaseCount; ++i)
      if (phase_[i].n) m.phases[i] = phase_metrics(phase_[i], dt);
    if (stop_overshoot_ >= 0) {
      m.stop_overshoot = stop_overshoot_;
      m.stop_final_error = stop_final_error_;
    }
    if (stop_settling_.found)
      m.stop_settling_time = std::max(0.0, *stop_settling_.found - o_.phases->reference_end);
  }
  if (recovery_.found) m.recovery_time = *recovery_.found - push_end_;
  if (reconvergence_.found)
    m.pitch_reconvergence_time = std::max(0.0, *reconvergence_.found - *o_.pitch_event_time);
  return m;
}

Metrics compute_metrics(const std::vector<TraceRow>& rows, const MetricsOptions& o) {
  if (rows.empty()) throw std::invalid_argument("compute_metrics: no rows");
  MetricsAccumulator acc(o);
  for (const TraceRow& r : rows) acc.add(r);
  return acc.finish();
}

}  // namespace sim
}  // namespace lpv_tracker
