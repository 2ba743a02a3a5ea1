// The slope speed governor (slope_governor.hpp) in closed loop on the two fault scenarios it is
// for, each against the bound its file states: too_steep_ramp (no stall longer than 0.5 s) and
// low_friction_ramp (no slide faster than 0.1 m/s). With the governor off the fault must still
// show (a stall of seconds, a slide of ~1 m/s), so the bounds are not met by the scenario alone.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>

#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "text_file.hpp"

namespace lt = lpv_tracker;
using lt::sim::ClosedLoop;
using lt::sim::ClosedLoopOptions;

namespace {

const std::string kConfig = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/";

lt::io::Scenario fault_scenario(const std::string& name) {
  return lt::io::load_scenario_file(kConfig + "scenarios/faults/" + name + ".yaml");
}

ClosedLoopOptions options(bool governor) {
  ClosedLoopOptions o;
  o.gains = lt::io::load_gain_file(kConfig + "gains/paper.yaml").schedule;
  o.kalman.r = std::pow(0.15 / 9.81, 2);  // the scenarios' accelerometer noise, eq. (25)
  o.governor = governor;                  // the Kalman pitch feeds it (estimator kf)
  return o;
}

// A stall: within the last 0.5 s a motor was at its torque limit and the robot advanced less
// than 2.5 cm along its heading (under 5 cm/s on average; its speed oscillates while the wheels
// hop and slip at the limit, so a window, not a sample). A slide: the ground speed above the
// wheel rim speed (horizontal), averaged over 0.2 s (impacts at creases last less).
constexpr double kStallTorqueFraction = 0.98, kStallWindow = 0.5, kStallAdvance = 0.025;
constexpr double kSlideWindow = 0.2;  // [s]

struct GovernedRun {
  double longest_stall = 0;   ///< [s]
  double max_slide = 0;       ///< [m/s]
  double final_x = 0;         ///< [m]
  double final_v_r0 = 0;      ///< the governed reference speed at the end [m/s]
  double max_speed_late = 0;  ///< max |ground speed| over the last 5 s [m/s]
  bool finite = true;
};

GovernedRun run(const lt::io::Scenario& sc, bool governor) {
  ClosedLoop loop(sc, options(governor));
  GovernedRun out;
  const double r = sc.robot.wheel_radius, t_late = sc.duration - 5.0;
  const auto stall_n = static_cast<std::size_t>(std::lround(kStallWindow / sc.control_dt));
  const auto slide_n = static_cast<std::size_t>(std::lround(kSlideWindow / sc.control_dt));
  std::deque<double> along, slip;  // per step: advance along the heading [m], slip speed [m/s]
  std::deque<bool> saturated;      // per step: a motor at its torque limit
  double stall = 0, last_x = loop.plant().state().position.x(),
         last_y = loop.plant().state().position.y();
  while (!loop.finished()) {
    const lt::sim::TraceRow& row = loop.step();
    const lt::sim::PlantState& st = loop.plant().state();
    out.finite &= std::isfinite(row.v_cmd) && std::isfinite(row.omega_cmd) &&
                  std::isfinite(row.v_r0) && std::isfinite(row.x_r) && std::isfinite(row.x);
    const double limit = kStallTorqueFraction * sc.robot.wheel_max_torque;
    along.push_back((st.position.x() - last_x) * std::cos(st.yaw) +
                    (st.position.y() - last_y) * std::sin(st.yaw));
    last_x = st.position.x();
    last_y = st.position.y();
    saturated.push_back(std::abs(st.left.torque) >= limit || std::abs(st.right.torque) >= limit);
    const double rim = 0.5 * r * (st.left.speed + st.right.speed) * std::cos(st.pitch);
    slip.push_back(st.ground_speed - rim);
    if (along.size() > stall_n) {
      along.pop_front();
      saturated.pop_front();
    }
    if (slip.size() > slide_n) slip.pop_front();
    const bool stalled = along.size() == stall_n &&
                         std::accumulate(along.begin(), along.end(), 0.0) < kStallAdvance &&
                         std::any_of(saturated.begin(), saturated.end(), [](bool s) { return s; });
    stall = !stalled ? 0.0 : stall > 0.0 ? stall + sc.control_dt : kStallWindow;
    out.longest_stall = std::max(out.longest_stall, stall);
    if (slip.size() == slide_n)
      out.max_slide =
          std::max(out.max_slide, std::accumulate(slip.begin(), slip.end(), 0.0) / slide_n);
    if (row.t >= t_late)
      out.max_speed_late = std::max(out.max_speed_late, std::abs(st.ground_speed));
    out.final_x = st.position.x();
    out.final_v_r0 = row.v_r0;
  }
  return out;
}

void report(const char* scenario, const char* key, double value) {
  ::testing::Test::RecordProperty(std::string(scenario) + "_" + key, std::to_string(value));
  std::printf("[governor] %s %s = %.4f\n", scenario, key, value);
}

// too_steep_ramp.yaml: "with the governor on, no stall longer than 0.5 s".
TEST(SlopeGovernorClosedLoop, TooSteepRampStopsBeforeTheRampInsteadOfStalling) {
  const auto sc = fault_scenario("too_steep_ramp");
  ASSERT_FALSE(sc.governor_enabled);  // the file keeps the fault run's default
  const double kMaxStall = 0.5;       // [s], the file's bound
  const GovernedRun off = run(sc, false), on = run(sc, true);
  ASSERT_TRUE(off.finite && on.finite);
  EXPECT_GT(off.longest_stall, 5.0);  // the fault: stalled for seconds
  EXPECT_LE(on.longest_stall, kMaxStall);
  // It stops on the 15 deg transition (x in [1.0, 1.39]) or at the foot of the 30 deg part,
  // holds there (the reference stays stopped while the slope is infeasible) and rolls nowhere.
  EXPECT_GT(on.final_x, 1.0);
  EXPECT_LT(on.final_x, 1.6);
  EXPECT_EQ(on.final_v_r0, 0.0);
  EXPECT_LT(on.max_speed_late, 0.02);  // [m/s]
  report("too_steep_ramp", "longest_stall_off_s", off.longest_stall);
  report("too_steep_ramp", "longest_stall_on_s", on.longest_stall);
  report("too_steep_ramp", "final_x_on_m", on.final_x);
}

// low_friction_ramp.yaml: "with the governor on (friction 0.5), no slide faster than 0.1 m/s".
TEST(SlopeGovernorClosedLoop, LowFrictionRampDoesNotSlide) {
  const auto sc = fault_scenario("low_friction_ramp");
  ASSERT_FALSE(sc.governor_enabled);
  ASSERT_DOUBLE_EQ(sc.governor.friction, 0.5);  // the worst surface of the scenario
  const double kMaxSlide = 0.1;                 // [m/s], the file's bound
  const GovernedRun off = run(sc, false), on = run(sc, true);
  ASSERT_TRUE(off.finite && on.finite);
  EXPECT_GT(off.max_slide, 0.5);  // the fault: it slides down the descent
  EXPECT_LE(on.max_slide, kMaxSlide);
  EXPECT_LE(on.longest_stall, 0.5);
  report("low_friction_ramp", "max_slide_off_m_s", off.max_slide);
  report("low_friction_ramp", "max_slide_on_m_s", on.max_slide);
  report("low_friction_ramp", "final_x_on_m", on.final_x);
}

// The scenario's governor section: the robot model from the robot file, the defaults, and a bad
// value refused naming the key.
TEST(SlopeGovernorScenario, TheSectionIsReadAndABadValueNamesItsKey) {
  const auto sc = fault_scenario("too_steep_ramp");
  EXPECT_DOUBLE_EQ(sc.governor.max_wheel_torque, 1.0);  // weak_motors.yaml
  EXPECT_DOUBLE_EQ(sc.governor.mass, sc.robot.total_mass());
  EXPECT_DOUBLE_EQ(sc.governor.caster_ahead, 0.33);
  EXPECT_DOUBLE_EQ(sc.governor.torque_margin, 0.9);
  EXPECT_DOUBLE_EQ(sc.governor.max_acceleration, 0.5);  // the default
  // paper_ramps has no section: off, friction min(tyre, ground) = 1.0
  const auto ramps = lt::io::load_scenario_file(kConfig + "scenarios/paper_ramps.yaml");
  EXPECT_FALSE(ramps.governor_enabled);
  EXPECT_DOUBLE_EQ(ramps.governor.friction, 1.0);

  namespace fs = std::filesystem;
  const std::string text = lt::test::replaced(
      lt::test::read_text(kConfig + "scenarios/faults/too_steep_ramp.yaml"),
      "robot: ../../robots/weak_motors.yaml", "robot: " + kConfig + "robots/weak_motors.yaml");
  const fs::path dir = fs::temp_directory_path() / ("lpv_governor_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto refused = [&](const std::string& from, const std::string& to, const std::string& key) {
    const std::string path = (dir / "bad.yaml").string();
    std::ofstream(path) << lt::test::replaced(text, from, to);
    try {
      lt::io::load_scenario_file(path);
      ADD_FAILURE() << "accepted " << to;
    } catch (const lt::io::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused("friction: 1.0\n  torque_margin", "friction: -0.2\n  torque_margin", "governor.friction");
  refused("torque_margin: 0.9", "torque_margin: 1.5", "governor.torque_margin");
  refused("enabled: false", "enabled: maybe", "governor.enabled");
  refused("friction_margin: 0.9", "friction_margins: 0.9", "governor.friction_margins");
  fs::remove_all(dir);
}

}  // namespace
