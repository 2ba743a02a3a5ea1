#include "lpv_tracker/sim/metrics.hpp"

#include <cmath>
#include <stdexcept>

namespace lpv_tracker {
namespace sim {

namespace {
double rms(double sum_sq, std::size_t n) {
  return n ? std::sqrt(sum_sq / double(n)) : 0.0;
}

/// Sums of one phase's rows.
struct PhaseSums {
  std::size_t n = 0, n_moving = 0, n_outside = 0;
  double s1 = 0, s2 = 0, s3 = 0, sgs = 0, sp = 0, skf = 0, sincl = 0, sacc = 0, sgyr = 0;
  PhaseMetrics m;

  void add(const TraceRow& r) {
    ++n;
    s1 += r.e1 * r.e1;
    s2 += r.e2 * r.e2;
    s3 += r.e3 * r.e3;
    m.max_abs_e1 = std::max(m.max_abs_e1, std::abs(r.e1));
    m.max_abs_e2 = std::max(m.max_abs_e2, std::abs(r.e2));
    m.max_abs_e3 = std::max(m.max_abs_e3, std::abs(r.e3));
    if (r.v_r0 > 0) {
      sgs += (r.ground_speed - r.v_r0) * (r.ground_speed - r.v_r0);
      ++n_moving;
    }
    sp += (r.theta_hat - r.theta_true) * (r.theta_hat - r.theta_true);
    skf += (r.theta_kf - r.theta_true) * (r.theta_kf - r.theta_true);
    sincl += (r.theta_incl - r.theta_true) * (r.theta_incl - r.theta_true);
    sacc += (r.theta_accel - r.theta_true) * (r.theta_accel - r.theta_true);
    sgyr += (r.theta_gyro - r.theta_true) * (r.theta_gyro - r.theta_true);
    m.max_abs_pitch_error_kf =
        std::max(m.max_abs_pitch_error_kf, std::abs(r.theta_kf - r.theta_true));
    n_outside += r.outside_polytope ? 1 : 0;
  }
  PhaseMetrics finish(double dt) {
    m.duration_s = double(n) * dt;
    m.rms_e1 = rms(s1, n);
    m.rms_e2 = rms(s2, n);
    m.rms_e3 = rms(s3, n);
    if (n_moving) m.ground_speed_rms_error = rms(sgs, n_moving);
    m.pitch_rmse = rms(sp, n);
    m.pitch_rmse_kf = rms(skf, n);
    m.pitch_rmse_incl = rms(sincl, n);
    m.pitch_rmse_accel = rms(sacc, n);
    m.pitch_rmse_gyro = rms(sgyr, n);
    m.time_outside_polytope = double(n_outside) * dt;
    return m;
  }
};

/// Per-phase metrics and the stop's settling (MetricsOptions::phases set).
void phase_metrics(const std::vector<TraceRow>& rows, const MetricsOptions& o, Metrics& m) {
  const PhaseSchedule& ps = *o.phases;
  std::array<PhaseSums, kRunPhaseCount> sums{};
  double overshoot = -1, final_error = -1;
  for (const TraceRow& r : rows) {
    const RunPhase p = ps.at(r.t);
    sums[std::size_t(p)].add(r);
    if (p == RunPhase::stop) {
      overshoot = std::max(overshoot, std::abs(r.e1));
      final_error = std::hypot(r.e1, r.e2);
    }
  }
  for (std::size_t i = 0; i < kRunPhaseCount; ++i)
    if (sums[i].n) m.phases[i] = sums[i].finish(o.control_dt);
  if (overshoot >= 0) {
    m.stop_overshoot = overshoot;
    m.stop_final_error = final_error;
  }
  const std::size_t hold = std::size_t(std::ceil(o.stop_settle_hold / o.control_dt));
  std::size_t run = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].t < ps.reference_end - 1e-9) continue;
    run = std::hypot(rows[i].e1, rows[i].e2) < o.stop_settle_tol ? run + 1 : 0;
    if (run > hold) {
      m.stop_settling_time = std::max(0.0, rows[i - hold].t - ps.reference_end);
      break;
    }
  }
}
}  // namespace

Metrics compute_metrics(const std::vector<TraceRow>& rows, const MetricsOptions& o) {
  if (rows.empty()) throw std::invalid_argument("compute_metrics: no rows");
  Metrics m;
  m.duration_s = double(rows.size()) * o.control_dt;
  double s1 = 0, s2 = 0, s3 = 0, sp = 0, skf = 0, sacc = 0, sgyr = 0, sgs = 0;
  double sincl = 0, sroll = 0;
  std::size_t n_slope = 0, n_outside = 0, n_slip = 0, n = 0;
  // With the phases, the whole-run metrics cover the reference's span only.
  const double span_end = o.phases ? o.phases->reference_end : INFINITY;
  for (const TraceRow& r : rows) {
    if (r.t >= span_end - 1e-9) continue;
    ++n;
    s1 += r.e1 * r.e1;
    s2 += r.e2 * r.e2;
    s3 += r.e3 * r.e3;
    m.max_abs_e2 = std::max(m.max_abs_e2, std::abs(r.e2));
    const auto sq = [&](double est) { return (est - r.theta_true) * (est - r.theta_true); };
    sp += sq(r.theta_hat);
    skf += sq(r.theta_kf);
    sacc += sq(r.theta_accel);
    sgyr += sq(r.theta_gyro);
    m.max_abs_pitch_error_kf =
        std::max(m.max_abs_pitch_error_kf, std::abs(r.theta_kf - r.theta_true));
    sincl += sq(r.theta_incl);
    sroll += (r.roll_incl - r.roll_true) * (r.roll_incl - r.roll_true);
    m.max_abs_pitch_error_incl =
        std::max(m.max_abs_pitch_error_incl, std::abs(r.theta_incl - r.theta_true));
    n_slip += r.incl_slip ? 1 : 0;
    if (std::abs(r.theta_true) > o.slope_threshold && r.v_r0 > 0) {
      sgs += (r.ground_speed - r.v_r0) * (r.ground_speed - r.v_r0);
      ++n_slope;
    }
    n_outside += r.outside_polytope ? 1 : 0;
  }
  m.metric_span_s = double(n) * o.control_dt;
  m.rms_e1 = rms(s1, n);
  m.rms_e2 = rms(s2, n);
  m.rms_e3 = rms(s3, n);
  m.pitch_rmse = rms(sp, n);
  m.pitch_rmse_kf = rms(skf, n);
  m.pitch_rmse_accel = rms(sacc, n);
  m.pitch_rmse_gyro = rms(sgyr, n);
  m.pitch_rmse_incl = rms(sincl, n);
  m.roll_rmse_incl = rms(sroll, n);
  m.incl_slip_time = double(n_slip) * o.control_dt;
  if (n_slope) m.ground_speed_rms_error = rms(sgs, n_slope);
  m.time_outside_polytope = double(n_outside) * o.control_dt;

  if (o.phases) phase_metrics(rows, o, m);

  // Recovery: the first disturbance ends at the last row of its first push_active run.
  const std::size_t n_all = rows.size();
  std::size_t k = 0;
  while (k < n_all && !rows[k].push_active) ++k;
  if (k < n_all) {
    while (k < n_all && rows[k].push_active) ++k;
    const double t_end = k < n_all ? rows[k].t : rows.back().t;
    const auto within = [&](const TraceRow& r) {
      return std::abs(r.e1) < o.recovery_position_tol && std::abs(r.e2) < o.recovery_position_tol &&
             std::abs(r.e3) < o.recovery_heading_tol;
    };
    // The first row after which the errors stay within the tolerances for recovery_hold.
    const std::size_t hold = std::size_t(std::ceil(o.recovery_hold / o.control_dt));
    std::size_t run = 0;
    for (std::size_t i = k; i < n_all; ++i) {
      run = within(rows[i]) ? run + 1 : 0;
      if (run > hold) {
        m.recovery_time = rows[i - hold].t - t_end;
        break;
      }
    }
  }
  // Pitch re-convergence: the first row from the event on after which the Kalman pitch error
  // stays within the tolerance for reconvergence_hold.
  if (o.pitch_event_time) {
    const std::size_t hold = std::size_t(std::ceil(o.reconvergence_hold / o.control_dt));
    std::size_t run = 0;
    for (std::size_t i = 0; i < n_all; ++i) {
      if (rows[i].t < *o.pitch_event_time - 1e-9) continue;
      run =
          std::abs(rows[i].theta_kf - rows[i].theta_true) < o.reconvergence_pitch_tol ? run + 1 : 0;
      if (run > hold) {
        m.pitch_reconvergence_time = std::max(0.0, rows[i - hold].t - *o.pitch_event_time);
        break;
      }
    }
  }
  return m;
}

}  // namespace sim
}  // namespace lpv_tracker
