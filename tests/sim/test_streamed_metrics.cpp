// The run metrics as lpv_sim computes them while the rows stream (MetricsAccumulator) must equal
// those of the whole series: the batch compute_metrics of commit 3efe146 (every row held to the
// end) is kept here as the reference, and both are compared field by field, bit for bit, on a
// closed-loop run and on synthetic rows whose settling searches restart; add() allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "lpv_tracker/sim/metrics.hpp"
#include "lpv_tracker/sim/run_phases.hpp"
#include "shipped_config.hpp"

namespace lt = lpv_tracker;
using lt::sim::test::shipped_gains;
using lt::sim::test::shipped_scenario;
using lt::sim::Metrics;
using lt::sim::MetricsOptions;
using lt::sim::PhaseMetrics;
using lt::sim::TraceRow;

namespace {

// ---- the batch reference: compute_metrics of commit 3efe146, unchanged but for its name --------
namespace batch {
double rms(double sum_sq, std::size_t n) {
  return n ? std::sqrt(sum_sq / double(n)) : 0.0;
}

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

void phase_metrics(const std::vector<TraceRow>& rows, const MetricsOptions& o, Metrics& m) {
  const lt::sim::PhaseSchedule& ps = *o.phases;
  std::array<PhaseSums, lt::sim::kRunPhaseCount> sums{};
  double overshoot = -1, final_error = -1;
  for (const TraceRow& r : rows) {
    const lt::sim::RunPhase p = ps.at(r.t);
    sums[std::size_t(p)].add(r);
    if (p == lt::sim::RunPhase::stop) {
      overshoot = std::max(overshoot, std::abs(r.e1));
      final_error = std::hypot(r.e1, r.e2);
    }
  }
  for (std::size_t i = 0; i < lt::sim::kRunPhaseCount; ++i)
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

Metrics compute_metrics(const std::vector<TraceRow>& rows, const MetricsOptions& o) {
  if (rows.empty()) throw std::invalid_argument("compute_metrics: no rows");
  Metrics m;
  m.duration_s = double(rows.size()) * o.control_dt;
  double s1 = 0, s2 = 0, s3 = 0, sp = 0, skf = 0, sacc = 0, sgyr = 0, sgs = 0;
  double sincl = 0, sroll = 0;
  std::size_t n_slope = 0, n_outside = 0, n_slip = 0, n = 0;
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
}  // namespace batch

// ---- comparison -------------------------------------------------------------------------------

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

#define EXPECT_SAME(field) \
  EXPECT_TRUE(same_bits(s.field, b.field)) << #field << ": " << s.field << " vs " << b.field
#define EXPECT_SAME_OPT(field)                                              \
  do {                                                                      \
    ASSERT_EQ(s.field.has_value(), b.field.has_value()) << #field;          \
    if (s.field) {                                                          \
      EXPECT_TRUE(same_bits(*s.field, *b.field))                            \
          << #field << ": " << *s.field << " vs " << *b.field;              \
    }                                                                       \
  } while (0)

void expect_same_phase(const PhaseMetrics& s, const PhaseMetrics& b) {
  EXPECT_SAME(duration_s);
  EXPECT_SAME(rms_e1);
  EXPECT_SAME(rms_e2);
  EXPECT_SAME(rms_e3);
  EXPECT_SAME(max_abs_e1);
  EXPECT_SAME(max_abs_e2);
  EXPECT_SAME(max_abs_e3);
  EXPECT_SAME_OPT(ground_speed_rms_error);
  EXPECT_SAME(pitch_rmse);
  EXPECT_SAME(pitch_rmse_kf);
  EXPECT_SAME(pitch_rmse_incl);
  EXPECT_SAME(pitch_rmse_accel);
  EXPECT_SAME(pitch_rmse_gyro);
  EXPECT_SAME(max_abs_pitch_error_kf);
  EXPECT_SAME(time_outside_polytope);
}

/// Every field of the streamed metrics `s` has the bits of the batch ones `b`.
void expect_same(const Metrics& s, const Metrics& b) {
  EXPECT_SAME(duration_s);
  EXPECT_SAME(metric_span_s);
  EXPECT_SAME(rms_e1);
  EXPECT_SAME(rms_e2);
  EXPECT_SAME(rms_e3);
  EXPECT_SAME(max_abs_e2);
  EXPECT_SAME_OPT(ground_speed_rms_error);
  EXPECT_SAME(pitch_rmse);
  EXPECT_SAME(pitch_rmse_kf);
  EXPECT_SAME(pitch_rmse_accel);
  EXPECT_SAME(pitch_rmse_gyro);
  EXPECT_SAME(time_outside_polytope);
  EXPECT_SAME_OPT(recovery_time);
  EXPECT_SAME(max_abs_pitch_error_kf);
  EXPECT_SAME(pitch_rmse_incl);
  EXPECT_SAME(max_abs_pitch_error_incl);
  EXPECT_SAME(roll_rmse_incl);
  EXPECT_SAME(incl_slip_time);
  EXPECT_SAME_OPT(pitch_reconvergence_time);
  EXPECT_SAME_OPT(stop_overshoot);
  EXPECT_SAME_OPT(stop_settling_time);
  EXPECT_SAME_OPT(stop_final_error);
  for (std::size_t i = 0; i < lt::sim::kRunPhaseCount; ++i) {
    ASSERT_EQ(s.phases[i].has_value(), b.phases[i].has_value()) << "phase " << i;
    if (s.phases[i]) expect_same_phase(*s.phases[i], *b.phases[i]);
  }
}

Metrics streamed(const std::vector<TraceRow>& rows, const MetricsOptions& o) {
  lt::sim::MetricsAccumulator acc(o);
  for (const TraceRow& r : rows) acc.add(r);
  EXPECT_EQ(acc.rows(), rows.size());
  return acc.finish();
}

}  // namespace

// faults/big_push on the plant (a 90 N push at 6 s; run on to 26 s so that the robot stops),
// with its phases and a pitch event: the accumulator fed row by row as lpv_sim does equals the
// batch metrics.
TEST(StreamedMetrics, EqualTheBatchOnesOnAClosedLoopRun) {
  lt::io::Scenario sc = shipped_scenario("faults/big_push");
  sc.duration = 26.0;
  lt::sim::ClosedLoopOptions o;
  o.gains = shipped_gains(lt::sim::ControllerKind::lpv);
  o.kalman.r = std::pow(0.15 / 9.81, 2);
  MetricsOptions mo;
  mo.control_dt = sc.control_dt;
  mo.pitch_event_time = 2.0;
  lt::sim::PhaseOptions po;
  po.time_step = sc.control_dt;
  mo.phases = lt::sim::run_phases(sc, po);

  lt::sim::MetricsAccumulator acc(mo);
  std::vector<TraceRow> rows;
  lt::sim::ClosedLoop loop(sc, o);
  while (!loop.finished()) {
    const TraceRow& r = loop.step();
    acc.add(r);
    rows.push_back(r);
  }
  const Metrics s = acc.finish(), b = batch::compute_metrics(rows, mo);
  // The run has what the whole-series metrics need: a push, a stop, a re-convergence.
  EXPECT_TRUE(b.recovery_time.has_value());
  EXPECT_TRUE(b.stop_settling_time.has_value());
  EXPECT_TRUE(b.pitch_reconvergence_time.has_value());
  expect_same(s, b);
  // Without the phases (every row counts, no phase metrics).
  mo.phases.reset();
  expect_same(streamed(rows, mo), batch::compute_metrics(rows, mo));
}

// Synthetic rows whose settling searches restart: each has a run of good rows exactly one hold
// long (which is not enough: the condition must hold for more than the hold) ended by a blip,
// then a long one; with a push that starts twice and a stop. Against the batch metrics and the
// answers worked out by hand.
TEST(StreamedMetrics, SettlingSearchesRestartAsTheBatchOnes) {
  MetricsOptions mo;  // 10 ms rows; holds: recovery 2 s, re-convergence 1 s, stop 1 s
  lt::io::Scenario sc = shipped_scenario("short_test");
  lt::sim::PhaseOptions po;
  po.time_step = 0.01;
  mo.phases = lt::sim::run_phases(sc, po);
  const double t_ref = mo.phases->reference_end;
  ASSERT_GT(t_ref, 8.0);  // room for the recovery before the stop
  const std::size_t i_ref = std::size_t(std::ceil(t_ref / 0.01 - 1e-7));  // first row after it
  mo.pitch_event_time = 1.0;
  std::vector<TraceRow> rows(i_ref + 400);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    TraceRow& r = rows[i];
    r.t = 0.01 * double(i);
    r.v_r0 = 0.3;
    r.ground_speed = 0.29;
    r.theta_true = 0.1;
    r.theta_kf = 0.1 + (i < 200 ? 0.1 : 0.0);  // re-converged from 2 s for exactly 1 s ...
    if (i == 300) r.theta_kf = 0.13;           // ... a blip at 3 s: held from 3.01 s
    r.push_active = (i >= 300 && i < 320) || (i >= 400 && i < 410);  // the first push: 3-3.2 s
    r.e1 = i >= 320 && i < 350 ? 0.05 : 0.001;  // recovered from 3.5 s for exactly 2 s ...
    if (i == 550) r.e2 = 0.03;                  // ... a blip at 5.5 s: held from 5.51 s
    if (i >= i_ref) r.e1 = i < i_ref + 50 ? 0.01 : 0.001;  // settled 0.5 s after the end ...
    if (i == i_ref + 150) r.e1 = 0.02;  // ... for exactly 1 s, a blip: from 1.51 s after it
  }
  const Metrics s = streamed(rows, mo), b = batch::compute_metrics(rows, mo);
  expect_same(s, b);
  ASSERT_TRUE(s.pitch_reconvergence_time && s.recovery_time && s.stop_settling_time);
  EXPECT_NEAR(*s.pitch_reconvergence_time, 3.01 - 1.0, 1e-9);
  EXPECT_NEAR(*s.recovery_time, 5.51 - 3.2, 1e-9);
  EXPECT_NEAR(*s.stop_settling_time, rows[i_ref + 151].t - t_ref, 1e-9);
  // A push that never ends, an event with too little run left: neither found, in both.
  for (TraceRow& r : rows) r.push_active = r.t >= 3.0;
  mo.pitch_event_time = rows.back().t - 0.5;
  const Metrics s2 = streamed(rows, mo), b2 = batch::compute_metrics(rows, mo);
  expect_same(s2, b2);
  EXPECT_FALSE(s2.recovery_time.has_value());
  EXPECT_FALSE(s2.pitch_reconvergence_time.has_value());
}

TEST(StreamedMetrics, NoRowsIsAnError) {
  const lt::sim::MetricsAccumulator acc{MetricsOptions{}};
  EXPECT_THROW(acc.finish(), std::invalid_argument);
  EXPECT_THROW(lt::sim::compute_metrics({}, MetricsOptions{}), std::invalid_argument);
}

// add() allocates nothing (lpv_sim calls it once per control period), with the phases set.
TEST(StreamedMetrics, AddAllocatesNothing) {
  MetricsOptions mo;
  mo.pitch_event_time = 1.0;
  mo.phases = lt::sim::run_phases(shipped_scenario("short_test"), lt::sim::PhaseOptions{});
  lt::sim::MetricsAccumulator acc(mo);
  TraceRow r;
  r.push_active = true;
  const long news = lt::test::count_allocations([&] {
    for (int i = 0; i < 2000; ++i) {
      r.t = 0.01 * i;
      r.push_active = i < 100;
      r.e1 = 0.001 * (i % 7);
      acc.add(r);
    }
  });
  EXPECT_EQ(news, 0);
  EXPECT_EQ(acc.rows(), 2000u);
  EXPECT_TRUE(acc.finish().recovery_time.has_value());
}
