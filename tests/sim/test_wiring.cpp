// The wiring layer (lpv_tracker/sim/wiring.hpp, plant_rig.hpp): names, default files, the
// polytope lookup, the K1 check, the R rule, the estimators' start, the IMU dropout rule, and a
// PlantRig that simulates exactly what sim::ClosedLoop simulates for a seed (the ROS plant node
// relies on that for its equivalence with lpv_sim).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "lpv_tracker/sim/plant_rig.hpp"
#include "lpv_tracker/sim/wiring.hpp"

namespace lt = lpv_tracker;
namespace ls = lpv_tracker::sim;

namespace {

const std::string kConfig = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/";

lt::io::Scenario short_test() {
  return lt::io::load_scenario_file(kConfig + "scenarios/short_test.yaml");
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// The SpecError of f(), or a failure.
template <typename F>
ls::SpecError spec_error(F&& f) {
  try {
    f();
  } catch (const ls::SpecError& e) {
    return e;
  }
  ADD_FAILURE() << "no SpecError";
  return ls::SpecError("", "");
}

}  // namespace

TEST(Wiring, NamesParseBackToTheirEnums) {
  for (auto k :
       {ls::ControllerKind::lpv, ls::ControllerKind::nonlinear, ls::ControllerKind::linear})
    EXPECT_EQ(ls::parse_controller_kind(ls::to_string(k)), k);
  for (auto k : {ls::EstimatorKind::kalman, ls::EstimatorKind::accelerometer,
                 ls::EstimatorKind::gyro, ls::EstimatorKind::truth,
                 ls::EstimatorKind::inclination})
    EXPECT_EQ(ls::parse_estimator_kind(ls::to_string(k)), k);
  for (auto k : {ls::PoseSource::truth, ls::PoseSource::odometry, ls::PoseSource::odometry_tilt})
    EXPECT_EQ(ls::parse_pose_source(ls::to_string(k)), k);
  for (auto m : {lt::TiltCompensationMode::feedforward_only,
                 lt::TiltCompensationMode::whole_command, lt::TiltCompensationMode::off})
    EXPECT_EQ(ls::parse_tilt_mode(ls::to_string(m)), m);
  // the command line's and the ROS parameters' spellings
  EXPECT_EQ(ls::parse_estimator_kind("kf"), ls::EstimatorKind::kalman);
  EXPECT_EQ(ls::parse_estimator_kind("inclination"), ls::EstimatorKind::inclination);
  EXPECT_EQ(ls::parse_pose_source("odometry-tilt"), ls::PoseSource::odometry_tilt);
  EXPECT_EQ(ls::parse_tilt_mode("whole"), lt::TiltCompensationMode::whole_command);
}

TEST(Wiring, AnUnknownNameListsTheChoices) {
  const ls::SpecError e = spec_error([] { ls::parse_controller_kind("pid"); });
  EXPECT_EQ(e.option(), "controller");
  EXPECT_STREQ(e.what(), "'pid' is not one of lpv|nonlinear|linear");
  EXPECT_EQ(spec_error([] { ls::parse_tilt_mode("half"); }).option(), "tilt_mode");
  EXPECT_EQ(spec_error([] { ls::parse_estimator_kind("magic"); }).option(), "estimator");
}

TEST(Wiring, DefaultGainFilesAndPolytope) {
  EXPECT_TRUE(ends_with(ls::default_gain_file(ls::ControllerKind::lpv), "/gains/paper.yaml"));
  EXPECT_TRUE(ends_with(ls::default_gain_file(ls::ControllerKind::linear), "/gains/linear.yaml"));
  EXPECT_TRUE(ends_with(ls::default_polytope_gain_file(), "/gains/paper.yaml"));

  ls::ControllerChoice c;  // lpv: the gain's own scheduling range
  c.gains = kConfig + "gains/paper_lpv.yaml";
  ls::ControllerSpec s = ls::load_controller_spec(c);
  EXPECT_EQ(s.gains_file, c.gains);
  EXPECT_EQ(s.polytope_min, s.gains.p_min);
  EXPECT_EQ(s.polytope_max, s.gains.p_max);

  c = {};
  c.kind = ls::ControllerKind::linear;  // the fixed gain; polytope from paper.yaml
  s = ls::load_controller_spec(c);
  EXPECT_TRUE(ends_with(s.gains_file, "/gains/linear.yaml"));
  EXPECT_EQ(s.gains.p_min, s.gains.p_max);
  EXPECT_DOUBLE_EQ(s.polytope_min, 0.2);
  EXPECT_DOUBLE_EQ(s.polytope_max, 0.5);
  EXPECT_STREQ(ls::make_controller(s)->name(), "linear");

  c = {};
  c.kind = ls::ControllerKind::nonlinear;  // no gain file at all
  c.gains = "/nonexistent/gains.yaml";
  s = ls::load_controller_spec(c);
  EXPECT_TRUE(s.gains_file.empty());
  EXPECT_DOUBLE_EQ(s.polytope_min, 0.2);
  EXPECT_STREQ(ls::make_controller(s)->name(), "nonlinear");
}

TEST(Wiring, BadGainFilesNameTheirSetting) {
  ls::ControllerChoice c;
  c.gains = "/nonexistent/gains.yaml";
  ls::SpecError e = spec_error([&] { ls::load_controller_spec(c); });
  EXPECT_EQ(e.option(), "gains");
  EXPECT_NE(std::string(e.what()).find("/nonexistent/gains.yaml"), std::string::npos) << e.what();

  c = {};
  c.kind = ls::ControllerKind::linear;
  c.polytope_gains = "/nonexistent/poly.yaml";
  EXPECT_EQ(spec_error([&] { ls::load_controller_spec(c); }).option(), "polytope_gains");

  c.polytope_gains.clear();  // a scheduled gain is no fixed gain
  c.gains = kConfig + "gains/paper.yaml";
  e = spec_error([&] { ls::load_controller_spec(c); });
  EXPECT_EQ(e.option(), "gains");
  EXPECT_EQ(std::string(e.what()),
            c.gains + ": K1: must be zero for the linear controller (a fixed gain)");

  ls::ControllerSpec s;  // and make_controller checks the same
  s.kind = ls::ControllerKind::linear;
  EXPECT_THROW(ls::make_controller(s), ls::SpecError);
}

TEST(Wiring, ASlopeGainMustMatchTheBodyRateSetting) {
  // slope_lpv.yaml is designed for omega sent unconverted (slope.omega_command body-rate):
  // with the body-rate conversion it leaves the cone (design.md 3.10), so it is refused.
  ls::ControllerChoice c;
  c.gains = kConfig + "gains/slope_lpv.yaml";
  EXPECT_TRUE(ls::load_controller_spec(c).gains.slope_aware);
  c.tilt.body_rate = true;
  ls::SpecError e = spec_error([&] { ls::load_controller_spec(c); });
  EXPECT_EQ(e.option(), "gains");
  const std::string what = e.what();
  EXPECT_EQ(what.rfind(c.gains + ": slope.omega_command: body-rate", 0), 0u) << what;
  EXPECT_NE(what.find("without lpv_sim --body-rate (ROS ~body_rate false)"), std::string::npos)
      << what;
  // A file designed for the converted command (yaw-rate) needs the conversion on.
  const std::string path = ::testing::TempDir() + "wiring_yaw_rate_gain.yaml";
  {
    std::ifstream in(c.gains);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "omega_command: \"body-rate\"";
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, from.size(), "omega_command: \"yaw-rate\"");
    std::ofstream(path) << text;
  }
  c.gains = path;
  c.allow_unverified_gains = true;  // its certificate is for the other model
  EXPECT_TRUE(ls::load_controller_spec(c).gains.slope_aware);  // body_rate still true
  c.tilt.body_rate = false;
  e = spec_error([&] { ls::load_controller_spec(c); });
  EXPECT_EQ(e.option(), "gains");
  EXPECT_NE(std::string(e.what()).find("with lpv_sim --body-rate (ROS ~body_rate true)"),
            std::string::npos)
      << e.what();
  // One-parameter files have no command model to match: both settings load.
  c = {};
  c.tilt.body_rate = true;
  EXPECT_NO_THROW(ls::load_controller_spec(c));
}

TEST(Wiring, KalmanRFromTheAccelerometerNoise) {
  EXPECT_DOUBLE_EQ(ls::kalman_r_from_accel_noise(0.15), std::pow(0.15 / 9.81, 2));
  EXPECT_DOUBLE_EQ(ls::kalman_r_from_accel_noise(0.0), 1e-8);  // a noiseless IMU: a floor
}

TEST(Wiring, EstimatorsStartAtAKnownPitchOrFromTheAccelerometer) {
  lt::ImuSample<double> level;
  level.specific_force << 0.0, 0.0, 9.81;
  ls::EstimatorSpec spec;
  spec.initial_pitch = 0.3;
  ls::Estimators known = ls::make_estimators(spec);
  known.update(level, {0.0, 0.0, 0.0});
  // started at 0.3 rad, then the level sample fused in (P00 = p0_pitch, not R)
  EXPECT_GT(known.kalman.estimate().pitch, 0.005);
  EXPECT_DOUBLE_EQ(known.gyro.estimate().pitch, 0.3);
  EXPECT_DOUBLE_EQ(known.accel.estimate().pitch, 0.0);
  EXPECT_EQ(known.selected(ls::EstimatorKind::gyro), &known.gyro.estimate());
  EXPECT_EQ(known.selected(ls::EstimatorKind::truth), nullptr);
  // the inclination filter starts at the known pitch too (roll 0 unless given)
  EXPECT_EQ(known.selected(ls::EstimatorKind::inclination), &known.inclination.estimate());
  EXPECT_DOUBLE_EQ(known.inclination.estimate().pitch, 0.3);
  EXPECT_DOUBLE_EQ(known.inclination.estimate().roll, 0.0);

  ls::Estimators first = ls::make_estimators(ls::EstimatorSpec{});
  first.update(level, {0.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(first.kalman.estimate().pitch, 0.0);
  EXPECT_DOUBLE_EQ(first.gyro.estimate().pitch, 0.0);
  EXPECT_DOUBLE_EQ(first.inclination.estimate().pitch, 0.0);
  EXPECT_DOUBLE_EQ(first.inclination.estimate().roll, 0.0);
}

TEST(Wiring, TheInclinationFilterTakesTheMountingCorrectedSample) {
  // A sensor turned by roll 0.1 rad and pitch 0.2 rad on a level body: it reads gravity in its
  // own axes, f_s = R_bs^T f_b. With the correction every estimator, the inclination filter's
  // roll included, starts level; without it they start at the mounting's tilt.
  const lt::Matrix3<double> r_bs = lt::imu_mounting_rotation(0.1, 0.2, 0.0);
  lt::ImuSample<double> raw;
  raw.specific_force = r_bs.transpose() * lt::Vector3<double>(0.0, 0.0, 9.81);
  ls::EstimatorSpec spec;
  spec.imu_correction.rotation = r_bs;
  ls::Estimators corrected = ls::make_estimators(spec);
  corrected.update(raw, {0.0, 0.0, 0.0});
  EXPECT_NEAR(corrected.accel.estimate().pitch, 0.0, 1e-12);
  EXPECT_NEAR(corrected.inclination.estimate().pitch, 0.0, 1e-12);
  EXPECT_NEAR(corrected.inclination.estimate().roll, 0.0, 1e-12);

  ls::Estimators uncorrected = ls::make_estimators(ls::EstimatorSpec{});
  uncorrected.update(raw, {0.0, 0.0, 0.0});
  EXPECT_NEAR(uncorrected.inclination.estimate().pitch, 0.2, 1e-9);
  EXPECT_GT(std::abs(uncorrected.inclination.estimate().roll), 0.05);
}

TEST(Wiring, TheGapTimeoutMustExceedTheImuPeriod) {
  const lt::ImuSampleTimingConfig<double> c = ls::imu_timing_config(0.05, 0.01);
  EXPECT_EQ(c.gap_timeout, 0.05);
  EXPECT_EQ(c.nominal_period, 0.01);
  EXPECT_EQ(spec_error([] { ls::imu_timing_config(0.01, 0.01); }).option(), "imu_gap_timeout");
}

TEST(PlantRig, SeedsTheImuFromTheScenarioSeed) {
  EXPECT_EQ(ls::imu_seed(0), 0x9E3779B97F4A7C15ull);
  EXPECT_EQ(ls::imu_seed(7), 7ull ^ 0x9E3779B97F4A7C15ull);
  const lt::io::Scenario s = short_test();
  const ls::PlantRig rig(s);
  EXPECT_EQ(rig.duration, ls::run_duration(s));
  EXPECT_EQ(rig.diff_drive.wheel_radius, s.robot.wheel_radius);
  EXPECT_EQ(rig.diff_drive.track_width, s.robot.track);
}

// The ROS plant node builds a PlantRig; lpv_sim's ClosedLoop builds one too: with the same
// wheel speeds they produce the same states and the same noisy IMU samples, bit for bit.
TEST(PlantRig, SimulatesWhatTheClosedLoopSimulates) {
  lt::io::Scenario s = short_test();
  s.duration = 1.0;
  ls::ClosedLoopOptions o;
  o.kalman.r = ls::kalman_r_from_accel_noise(s.imu.accel_noise_std);
  ls::ClosedLoop loop(s, o);
  ls::PlantRig rig(s);
  int samples = 0;
  while (!loop.finished()) {
    const ls::TraceRow row = loop.step();  // consumes the samples of the last advance
    std::vector<ls::StampedImuSample> mine;
    while (rig.imu.has_sample()) mine.push_back(rig.imu.pop());
    const auto& theirs = loop.last_imu_samples();
    ASSERT_EQ(mine.size(), theirs.size()) << "at t = " << row.t;
    for (std::size_t i = 0; i < mine.size(); ++i) {
      EXPECT_EQ(mine[i].time, theirs[i].time);
      EXPECT_EQ(mine[i].measured.specific_force, theirs[i].measured.specific_force);
      EXPECT_EQ(mine[i].measured.angular_rate, theirs[i].measured.angular_rate);
      ++samples;
    }
    EXPECT_EQ(row.x, rig.plant.state().position.x());
    EXPECT_EQ(row.y, rig.plant.state().position.y());
    EXPECT_EQ(row.theta_true, rig.plant.state().pitch);
    rig.plant.set_wheel_speed_targets(row.wheel_left, row.wheel_right);
    rig.plant.step(s.control_dt, &rig.imu);
  }
  EXPECT_GT(samples, 90);
}
