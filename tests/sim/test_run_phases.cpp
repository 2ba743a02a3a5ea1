// The phase splitter (sim/run_phases.hpp) against boundaries worked out by hand from the
// scenario, the per-phase metrics and the stop's settling (sim/metrics.hpp), and the phases
// each shipped scenario must have.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/metrics.hpp"
#include "lpv_tracker/sim/run_phases.hpp"
#include "sim_test_support.hpp"

namespace lpv_tracker {
namespace {

using sim::RunPhase;
using sim::test::deg;

constexpr double kPi = sim::test::kPi;

/// Line 4 m at 0.4 m/s, 90 deg left arc of radius 1 m at 0.3 m/s, line 2 m at 0.4 m/s; speed
/// ramps of 1 s, start and stop ramps of 2 s; a 10 deg strip from x = 1.5 to 2.5 under line 1;
/// a push at t = 12 s (0.2 s) on the arc; 26 s run.
io::Scenario known_scenario() {
  io::Scenario sc;
  sc.duration = 26.0;
  sc.reference.speed_transition_time = 1.0;
  sc.reference.start_stop_time = 2.0;
  sc.reference.segments = {Segment<double>::line(4.0, 0.4),
                           Segment<double>::arc(1.0, kPi / 2, 0.3),
                           Segment<double>::line(2.0, 0.4)};
  sc.terrain = sim::test::strip_terrain(1.5, {{1.0, deg(10), 1.0}});
  sim::Disturbance d;
  d.time = 12.0;
  d.duration = 0.2;
  sc.disturbances = {d};
  return sc;
}

TEST(RunPhases, KnownBoundaries) {
  sim::PhaseOptions o;
  o.time_step = 0.001;
  const sim::PhaseSchedule ps = sim::run_phases(known_scenario(), o);
  // Creases where the path meets and leaves the strip (along-path s = 1.5 and 2.5 m).
  ASSERT_EQ(ps.crease_arc_lengths.size(), 2u);
  EXPECT_NEAR(ps.crease_arc_lengths[0], 1.5, o.path_step);
  EXPECT_NEAR(ps.crease_arc_lengths[1], 2.5, o.path_step);
  // Start: ramp 0 -> 0.4 m/s over 2 s covers 0.4 m; start-up ends 3 s later at s = 1.6 m.
  const double t_startup = 5.0;
  // Crease until s = 1.7 m, slope to 2.3 m, crease to 2.7 m (at 0.4 m/s).
  const double t_slope = t_startup + 0.1 / 0.4, t_crease2 = t_slope + 0.6 / 0.4,
               t_flat = t_crease2 + 0.4 / 0.4;
  // Ramp 0.4 -> 0.3 m/s centred on the join: s(T/2) = T (v_a / 2 + 3 dv / 32) before it.
  const double before0 = 0.2 - 0.3 / 32, after0 = 0.35 - before0;
  const double t_ramp1 = t_flat + (4.0 - before0 - 2.7) / 0.4;
  const double before1 = 0.15 + 0.3 / 32, after1 = 0.35 - before1;
  const double t_turn = t_ramp1 + 1.0;
  const double t_ramp2 = t_turn + (kPi / 2 - after0 - before1) / 0.3;
  const double t_line = t_ramp2 + 1.0;
  const double t_stop = t_line + (2.0 - after1 - 0.4) / 0.4;
  const double t_end = t_stop + 2.0;
  EXPECT_NEAR(ps.reference_end, t_end, 1e-9);
  const struct {
    double t;
    RunPhase phase;
  } expected[] = {
      {0.0, RunPhase::startup},       {t_startup, RunPhase::crease},
      {t_slope, RunPhase::slope},     {t_crease2, RunPhase::crease},
      {t_flat, RunPhase::flat_straight}, {t_ramp1, RunPhase::speed_change},
      {t_turn, RunPhase::flat_turn},  {12.0, RunPhase::push},
      {15.2, RunPhase::flat_turn},    {t_ramp2, RunPhase::speed_change},
      {t_line, RunPhase::flat_straight}, {t_stop, RunPhase::stop},
      {t_end + 3.0, RunPhase::after_stop}};
  ASSERT_EQ(ps.intervals.size(), std::size(expected));
  // Boundaries to one time step, crease ones to one path step at 0.4 m/s.
  const double tol = 1.5 * o.time_step + o.path_step / 0.4;
  for (std::size_t i = 0; i < ps.intervals.size(); ++i) {
    EXPECT_EQ(ps.intervals[i].phase, expected[i].phase) << i;
    EXPECT_NEAR(ps.intervals[i].t0, expected[i].t, tol)
        << i << " " << sim::to_string(ps.intervals[i].phase);
  }
  EXPECT_NEAR(ps.intervals.back().t1, 26.0, 1e-9);
  EXPECT_EQ(ps.at(6.0), RunPhase::slope);
  EXPECT_EQ(ps.at(13.0), RunPhase::push);
  EXPECT_NEAR(ps.time_in(RunPhase::push), 3.2, 2 * o.time_step);
}

TEST(RunPhases, StepStartAndStopHaveStartupAndStopPhases) {
  io::Scenario sc = known_scenario();
  sc.reference.start_stop_time = 0.0;
  sc.disturbances.clear();
  const sim::PhaseSchedule ps = sim::run_phases(sc);
  EXPECT_EQ(ps.intervals.front().phase, RunPhase::startup);
  EXPECT_NEAR(ps.intervals.front().t1, 3.0, 0.011);  // only the settling after the step
  EXPECT_NEAR(ps.time_in(RunPhase::stop), 3.0, 0.011);
  EXPECT_EQ(ps.time_in(RunPhase::push), 0.0);
}

TEST(RunPhases, BadOptionsNameTheField) {
  sim::PhaseOptions o;
  o.crease_distance = -1;
  try {
    sim::run_phases(known_scenario(), o);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("crease_distance"), std::string::npos) << e.what();
  }
}

TEST(RunPhases, MetricsPerPhaseAndStop) {
  const io::Scenario sc = known_scenario();
  sim::MetricsOptions mo;
  mo.phases = sim::run_phases(sc);
  std::vector<sim::TraceRow> rows;
  for (int k = 0; k < 2600; ++k) {
    sim::TraceRow r;
    r.t = 0.01 * k;
    const RunPhase p = mo.phases->at(r.t);
    // e1 = 3 mm on the slope, 1 mm elsewhere; after the reference e1 decays from 10 mm to 0
    // over 1 s.
    r.e1 = p == RunPhase::slope ? 0.003 : 0.001;
    const double after = r.t - mo.phases->reference_end;
    if (after >= 0) r.e1 = std::max(0.0, 0.01 * (1 - after));
    r.v_r0 = 0.4;
    r.ground_speed = p == RunPhase::slope ? 0.38 : 0.4;
    rows.push_back(r);
  }
  const sim::Metrics m = sim::compute_metrics(rows, mo);
  const auto& slope = m.phases[std::size_t(RunPhase::slope)];
  ASSERT_TRUE(slope.has_value());
  EXPECT_NEAR(slope->rms_e1, 0.003, 1e-12);
  EXPECT_NEAR(slope->duration_s, 1.5, 0.011);
  ASSERT_TRUE(slope->ground_speed_rms_error.has_value());
  EXPECT_NEAR(*slope->ground_speed_rms_error, 0.02, 1e-12);
  EXPECT_NEAR(m.phases[std::size_t(RunPhase::flat_turn)]->rms_e1, 0.001, 1e-12);
  // The whole-run metrics stop at the reference end: the 10 mm after it do not count.
  EXPECT_LT(m.rms_e1, 0.003);
  EXPECT_NEAR(m.metric_span_s, mo.phases->reference_end, 0.011);
  ASSERT_TRUE(m.stop_overshoot && m.stop_settling_time && m.stop_final_error);
  EXPECT_NEAR(*m.stop_overshoot, 0.01, 1e-4);
  EXPECT_NEAR(*m.stop_settling_time, 0.5, 0.011);  // below 5 mm from half-way on
  EXPECT_NEAR(*m.stop_final_error, 0.0, 1e-12);
  // Without the schedule there are no phase metrics and every row counts.
  mo.phases.reset();
  const sim::Metrics all = sim::compute_metrics(rows, mo);
  EXPECT_FALSE(all.phases[std::size_t(RunPhase::slope)].has_value());
  EXPECT_FALSE(all.stop_overshoot.has_value());
  EXPECT_GT(all.rms_e1, m.rms_e1);
}

io::Scenario shipped(const std::string& name) {
  return io::load_scenario_file(std::string(LPV_TRACKER_SOURCE_DIR) + "/config/scenarios/" + name +
                                ".yaml");
}

TEST(RunPhases, ShippedScenariosHaveTheirPhases) {
  // paper_ramps: climb and descent (30 deg slope, creases), flat turns, speed changes, a push.
  const sim::PhaseSchedule ramps = sim::run_phases(shipped("paper_ramps"));
  for (RunPhase p : {RunPhase::startup, RunPhase::slope, RunPhase::crease, RunPhase::speed_change,
                     RunPhase::flat_turn, RunPhase::flat_straight, RunPhase::push, RunPhase::stop})
    EXPECT_GT(ramps.time_in(p), 0.5) << "paper_ramps " << sim::to_string(p);
  EXPECT_EQ(ramps.crease_arc_lengths.size(), 8u);  // 4 on the climb, 4 on the descent
  // paper_curve: two humps (slopes, creases), the flat half-circle, speed changes; no push.
  const sim::PhaseSchedule curve = sim::run_phases(shipped("paper_curve"));
  for (RunPhase p : {RunPhase::startup, RunPhase::slope, RunPhase::crease, RunPhase::speed_change,
                     RunPhase::flat_turn, RunPhase::flat_straight, RunPhase::stop})
    EXPECT_GT(curve.time_in(p), 0.5) << "paper_curve " << sim::to_string(p);
  EXPECT_EQ(curve.time_in(RunPhase::push), 0.0);
  EXPECT_EQ(curve.crease_arc_lengths.size(), 8u);  // each hump: 4 slope changes
}

}  // namespace
}  // namespace lpv_tracker
