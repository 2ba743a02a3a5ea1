// sim::ClosedLoop (lpv_sim) with the scenario's command_limits: off by default and, when set so
// high that they never bind, the same trace bit for bit (the paper reproduction unchanged);
// when they bind, every step's command within them and flagged in the status column.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"

namespace lt = lpv_tracker;
using lt::sim::ClosedLoop;
using lt::sim::ClosedLoopOptions;
using lt::sim::TraceRow;

namespace {

const std::string kConfig = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/";

std::vector<TraceRow> run(const lt::io::Scenario& s) {
  ClosedLoopOptions o;
  o.gains = lt::io::load_gain_file(kConfig + "gains/paper.yaml").schedule;
  o.kalman.r = std::pow(0.15 / 9.81, 2);
  ClosedLoop loop(s, o);
  std::vector<TraceRow> rows;
  while (!loop.finished()) rows.push_back(loop.step());
  return rows;
}

lt::AxisLimits<double> axis(double v, double a) {
  lt::AxisLimits<double> l;
  l.has_velocity_limits = l.has_acceleration_limits = true;
  l.max_velocity = v;
  l.min_velocity = -v;
  l.max_acceleration = a;
  l.min_acceleration = -a;
  return l;
}

}  // namespace

TEST(ClosedLoopLimits, LimitsThatNeverBindChangeNothing) {
  lt::io::Scenario s = lt::io::load_scenario_file(kConfig + "scenarios/short_test.yaml");
  s.duration = 4.0;
  const std::vector<TraceRow> plain = run(s);
  s.command_limits.linear = axis(100.0, 1e4);
  s.command_limits.angular = axis(100.0, 1e4);
  const std::vector<TraceRow> high = run(s);
  ASSERT_EQ(plain.size(), high.size());
  for (std::size_t k = 0; k < plain.size(); ++k) {
    ASSERT_EQ(plain[k].v_cmd, high[k].v_cmd) << k;
    ASSERT_EQ(plain[k].omega_cmd, high[k].omega_cmd) << k;
    ASSERT_EQ(plain[k].x, high[k].x) << k;
    ASSERT_EQ(plain[k].status, high[k].status) << k;
  }
}

TEST(ClosedLoopLimits, BindingLimitsHoldAtEveryStepAndAreFlagged) {
  lt::io::Scenario s = lt::io::load_scenario_file(kConfig + "scenarios/short_test.yaml");
  s.duration = 6.0;
  const double v_max = 0.3, a_max = 0.5;  // the reference runs at 0.4 m/s
  s.command_limits.linear = axis(v_max, a_max);
  s.command_limits.angular = axis(1.0, 2.0);
  const std::vector<TraceRow> rows = run(s);
  double v_prev = 0.0, w_prev = 0.0;
  int velocity_limited = 0, acceleration_limited = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const TraceRow& r = rows[k];
    ASSERT_LE(std::abs(r.v_cmd), v_max) << k;
    ASSERT_LE(std::abs(r.omega_cmd), 1.0) << k;
    ASSERT_LE(std::abs(r.v_cmd - v_prev), a_max * s.control_dt * (1 + 1e-9)) << k;
    ASSERT_LE(std::abs(r.omega_cmd - w_prev), 2.0 * s.control_dt * (1 + 1e-9)) << k;
    velocity_limited += (r.status & 8u) ? 1 : 0;
    acceleration_limited += (r.status & 16u) ? 1 : 0;
    v_prev = r.v_cmd;
    w_prev = r.omega_cmd;
  }
  EXPECT_GT(velocity_limited, 100);
  EXPECT_GT(acceleration_limited, 10);
}
