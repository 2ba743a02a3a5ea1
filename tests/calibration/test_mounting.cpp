// IMU mounting calibration (mounting_calibration.hpp) on synthetic recordings with a known
// answer: quasi-static windows whose specific force is g R_bs^T u(tilt) + white noise and whose
// gyro reads the bias + white noise. Checks that the offsets and bias are recovered within a few
// standard errors, that a design that cannot separate an offset is refused naming it, and that
// the chi-square check fails when the mounting changes inside the recording.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "lpv_tracker/calibration/mounting_calibration.hpp"
#include "lpv_tracker/imu_mounting.hpp"

namespace lpv_tracker {
namespace calibration {
namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double d) { return d * kPi / 180.0; }

struct Pose {
  double duration;      ///< [s]
  double roll, pitch;   ///< body tilt [rad]
  Eigen::Vector3d offsets;  ///< mounting during it [rad]
};

/// Poses back to back (1 s of motion between them: a fast turn), at 100 Hz.
struct Synthetic {
  ImuRecording rec;
  std::vector<std::pair<double, double>> spans;  ///< each pose's [start, end] [s]
};

Synthetic make(const std::vector<Pose>& poses, const Eigen::Vector3d& bias, std::uint64_t seed,
               double accel_noise = 0.15, double gyro_noise = 0.002) {
  Synthetic s;
  s.rec.file = "synthetic";
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const double Ts = 0.01, g = 9.81;
  double t = 0.0;
  for (const Pose& p : poses) {
    const Eigen::Matrix3d R = imu_mounting_rotation(p.offsets(0), p.offsets(1), p.offsets(2));
    const Eigen::Vector3d u(std::sin(p.pitch), std::sin(p.roll) * std::cos(p.pitch),
                            std::cos(p.roll) * std::cos(p.pitch));
    const double start = t;
    for (int k = 0; k < int(std::lround(p.duration / Ts)); ++k, t += Ts) {
      ImuSample<double> x;
      x.specific_force = g * (R.transpose() * u) + accel_noise * Eigen::Vector3d(N(rng), N(rng), N(rng));
      x.angular_rate = bias + gyro_noise * Eigen::Vector3d(N(rng), N(rng), N(rng));
      s.rec.time.push_back(t);
      s.rec.samples.push_back(x);
    }
    s.spans.push_back({start, t - Ts});
    for (int k = 0; k < 100; ++k, t += Ts) {  // turning to the next pose
      ImuSample<double> x;
      x.specific_force = Eigen::Vector3d(0.0, 0.5, g);
      x.angular_rate = bias + Eigen::Vector3d(0.0, 0.0, 3.0);
      s.rec.time.push_back(t);
      s.rec.samples.push_back(x);
    }
  }
  check_recording(s.rec);
  return s;
}

RestWindow window(const Synthetic& s, std::size_t i, RestGround g, int other = -1) {
  RestWindow w;
  w.start = s.spans[i].first + 0.5;  // away from the edges
  w.end = s.spans[i].second - 0.5;
  w.ground = g;
  w.other = other;
  return w;
}

const Eigen::Vector3d kOffsets(rad(1.0), rad(2.0), rad(-3.0));
const Eigen::Vector3d kBias(0.004, -0.015, 0.002);
const double kSlope = rad(10.0);

void expect_recovered(const MountingResult& r, double sigmas = 4.0) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(std::isfinite(r.se_offsets(k)));
    EXPECT_NEAR(r.offsets(k), kOffsets(k), sigmas * r.se_offsets(k)) << "offset " << k;
    EXPECT_NEAR(r.gyro_bias(k), kBias(k), sigmas * r.se_gyro_bias(k)) << "bias " << k;
    EXPECT_LT(r.se_offsets(k), rad(0.1));  // well determined by 20 s windows
  }
}

// Level ground, then up and down the fall line of a 10 deg slope, then level again: every
// offset and the bias are recovered within 4 standard errors, and the fit is consistent.
TEST(MountingCalibration, RecoversOffsetsAndBiasFromLevelAndSlopeBothWays) {
  const Synthetic s = make({{20, 0, 0, kOffsets},
                            {20, 0, kSlope, kOffsets},
                            {20, 0, -kSlope, kOffsets},
                            {20, 0, 0, kOffsets}},
                           kBias, 7);
  const std::vector<RestWindow> w = {window(s, 0, RestGround::level),
                                     window(s, 1, RestGround::fall_line),
                                     window(s, 2, RestGround::reverse, 1),
                                     window(s, 3, RestGround::same, 0)};
  const MountingResult r = calibrate_mounting(s.rec, w);
  ASSERT_TRUE(r.identified) << (r.problems.empty() ? "" : r.problems[0]);
  expect_recovered(r);
  EXPECT_TRUE(r.consistent) << r.accel_chi_square << " / " << r.accel_chi_square_bound;
  EXPECT_EQ(r.accel_dof, 12 - 5);  // 3 offsets, |g|, the slope's pitch
  EXPECT_EQ(r.gyro_dof, 9);
  EXPECT_NEAR(r.windows[1].pitch, kSlope, 1e-3);
  EXPECT_NEAR(r.windows[2].pitch, -kSlope, 1e-3);
  EXPECT_NEAR(r.gravity, 9.81, 1e-2);
}

// The slope alone, driven up and down its fall line, with an unknown slope angle: all three
// offsets are observable (the sum of the two readings is the plane's normal, the difference
// body x); one degree of freedom is left over (both readings have the same |g|).
TEST(MountingCalibration, SlopeBothWaysAloneDeterminesAllOffsets) {
  const Synthetic s = make({{20, 0, kSlope, kOffsets}, {20, 0, -kSlope, kOffsets}}, kBias, 8);
  const MountingResult r = calibrate_mounting(
      s.rec, {window(s, 0, RestGround::fall_line), window(s, 1, RestGround::reverse, 0)});
  ASSERT_TRUE(r.identified) << (r.problems.empty() ? "" : r.problems[0]);
  expect_recovered(r);
  EXPECT_EQ(r.accel_dof, 6 - 5);
  EXPECT_EQ(r.gyro_dof, 3);
  EXPECT_NEAR(r.windows[0].pitch, kSlope, 1e-3);
}

// Known, non-level tilts on two headings fix the yaw offset too.
TEST(MountingCalibration, KnownTiltsOnTwoHeadingsDetermineTheYaw) {
  const Synthetic s =
      make({{20, 0, kSlope, kOffsets}, {20, kSlope, 0, kOffsets}, {20, 0, 0, kOffsets}}, kBias, 9);
  std::vector<RestWindow> w = {window(s, 0, RestGround::known), window(s, 1, RestGround::known),
                               window(s, 2, RestGround::level)};
  w[0].pitch = kSlope;
  w[1].roll = kSlope;
  const MountingResult r = calibrate_mounting(s.rec, w);
  ASSERT_TRUE(r.identified) << (r.problems.empty() ? "" : r.problems[0]);
  expect_recovered(r);
  EXPECT_TRUE(r.consistent);
}

bool mentions(const MountingResult& r, const std::string& what) {
  for (const std::string& p : r.problems)
    if (p.find(what) != std::string::npos) return true;
  return false;
}

// One rest pose on level ground: roll and pitch are seen, the yaw is not; refused naming it.
TEST(MountingCalibration, OneLevelRestRefusesTheYaw) {
  const Synthetic s = make({{20, 0, 0, kOffsets}}, kBias, 10);
  const MountingResult r = calibrate_mounting(s.rec, {window(s, 0, RestGround::level)});
  EXPECT_FALSE(r.identified);
  EXPECT_TRUE(r.observable[0]);
  EXPECT_TRUE(r.observable[1]);
  EXPECT_FALSE(r.observable[2]);
  EXPECT_TRUE(mentions(r, "one rest pose"));
  EXPECT_TRUE(mentions(r, "yaw offset is not observable"));
  EXPECT_FALSE(std::isfinite(r.se_offsets(2)));
}

// Two headings on ground of unknown tilt: the offsets add to the tilts; refused.
TEST(MountingCalibration, UnknownTiltsRefuseRollAndPitch) {
  const Synthetic s = make({{20, 0, kSlope, kOffsets}, {20, kSlope, 0, kOffsets}}, kBias, 11);
  const MountingResult r = calibrate_mounting(
      s.rec, {window(s, 0, RestGround::free), window(s, 1, RestGround::free)});
  EXPECT_FALSE(r.identified);
  EXPECT_FALSE(r.observable[0]);
  EXPECT_FALSE(r.observable[1]);
  EXPECT_FALSE(r.observable[2]);
  EXPECT_TRUE(mentions(r, "roll/pitch offsets are not observable"));
}

// The same slope driven both ways but not along its fall line (free tilt): roll and pitch are
// determined (the plane's normal), the yaw is not.
TEST(MountingCalibration, PlaneBothWaysWithFreeTiltGivesRollAndPitchOnly) {
  const Synthetic s =
      make({{20, rad(3.0), kSlope, kOffsets}, {20, -rad(3.0), -kSlope, kOffsets}}, kBias, 12);
  const MountingResult r = calibrate_mounting(
      s.rec, {window(s, 0, RestGround::free), window(s, 1, RestGround::reverse, 0)});
  EXPECT_FALSE(r.identified);
  EXPECT_TRUE(r.observable[0]);
  EXPECT_TRUE(r.observable[1]);
  EXPECT_FALSE(r.observable[2]);
}

// The mounting pitch moved by 0.5 deg between the slope and the last level window (a knocked
// IMU): the model has one mounting, the chi-square says the recording does not fit it.
TEST(MountingCalibration, ChiSquareFailsWhenTheMountingChangesInTheRecording) {
  const Eigen::Vector3d moved = kOffsets + Eigen::Vector3d(0.0, rad(0.5), 0.0);
  const Synthetic s = make({{20, 0, 0, kOffsets},
                            {20, 0, kSlope, kOffsets},
                            {20, 0, -kSlope, kOffsets},
                            {20, 0, 0, moved}},
                           kBias, 13);
  const std::vector<RestWindow> w = {window(s, 0, RestGround::level),
                                     window(s, 1, RestGround::fall_line),
                                     window(s, 2, RestGround::reverse, 1),
                                     window(s, 3, RestGround::level)};
  const MountingResult r = calibrate_mounting(s.rec, w);
  EXPECT_FALSE(r.consistent);
  EXPECT_GT(r.accel_chi_square, r.accel_chi_square_bound);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("inconsistent with the model"), std::string::npos);
  // The same recording without the moved window fits.
  const MountingResult ok = calibrate_mounting(s.rec, {w[0], w[1], w[2]});
  EXPECT_TRUE(ok.consistent) << ok.accel_chi_square << " / " << ok.accel_chi_square_bound;
}

// A window during a turn is not at rest: the gyro residuals say so.
TEST(MountingCalibration, GyroChiSquareFailsOnAWindowThatTurns) {
  const Synthetic s = make({{20, 0, 0, kOffsets}, {20, 0, kSlope, kOffsets}}, kBias, 14);
  RestWindow turning;
  turning.start = s.spans[0].second + 0.1;
  turning.end = turning.start + 0.8;
  turning.ground = RestGround::level;
  MountingOptions o;
  o.min_window_seconds = 0.5;
  o.block_seconds = 0.2;
  const MountingResult r = calibrate_mounting(
      s.rec, {window(s, 0, RestGround::level), turning, window(s, 1, RestGround::fall_line)}, o);
  EXPECT_FALSE(r.consistent);
  EXPECT_GT(r.gyro_chi_square, r.gyro_chi_square_bound);
}

TEST(MountingCalibration, BadWindowsAreRefusedNamingThem) {
  const Synthetic s = make({{20, 0, 0, kOffsets}, {20, 0, kSlope, kOffsets}}, kBias, 15);
  auto refused = [&](const std::vector<RestWindow>& w, const std::string& what) {
    try {
      calibrate_mounting(s.rec, w);
      ADD_FAILURE() << "accepted, expected: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  RestWindow a = window(s, 0, RestGround::level);
  refused({}, "no rest windows");
  RestWindow late = a;
  late.end = 1e3;
  refused({late}, "window 1 [");
  refused({late}, "outside the recording");
  RestWindow shortw = a;
  shortw.end = shortw.start + 1.0;
  refused({shortw}, "shorter than 2 s");
  refused({a, a}, "window 2 [");
  refused({a, a}, "overlaps window 1");
  RestWindow rev = window(s, 1, RestGround::reverse, 1);
  refused({a, rev}, "reverse needs an earlier window's number");
}

TEST(MountingCalibration, ParsesWindowSpecs) {
  RestWindow w = parse_rest_window("2.5:10:level");
  EXPECT_DOUBLE_EQ(w.start, 2.5);
  EXPECT_DOUBLE_EQ(w.end, 10.0);
  EXPECT_EQ(w.ground, RestGround::level);
  w = parse_rest_window("1:5:known:10:-2");
  EXPECT_EQ(w.ground, RestGround::known);
  EXPECT_NEAR(w.pitch, rad(10.0), 1e-15);
  EXPECT_NEAR(w.roll, rad(-2.0), 1e-15);
  w = parse_rest_window("1:5:reverse:2");
  EXPECT_EQ(w.ground, RestGround::reverse);
  EXPECT_EQ(w.other, 1);
  EXPECT_EQ(parse_rest_window("1:5:fall-line").ground, RestGround::fall_line);
  EXPECT_EQ(parse_rest_window("1:5:same:1").other, 0);
  for (const char* bad : {"1:5", "1:5:flat", "a:5:level", "1:5:known:3", "1:5:reverse:0",
                          "1:5:level:2", "1:5:same:1.5"})
    EXPECT_THROW(parse_rest_window(bad), std::invalid_argument) << bad;
}

// The rotation's conventions: a sensor nose up by p reads a_x = +g sin(p) on level ground; the
// offsets round-trip.
TEST(ImuMounting, SignsAndRoundTrip) {
  const Eigen::Matrix3d R = imu_mounting_rotation(0.0, rad(2.0), 0.0);
  const Eigen::Vector3d f = R.transpose() * Eigen::Vector3d(0, 0, 9.81);
  EXPECT_NEAR(f.x(), 9.81 * std::sin(rad(2.0)), 1e-12);
  EXPECT_NEAR(accelerometer_pitch(f), rad(2.0), 1e-12);
  const Eigen::Matrix3d Rr = imu_mounting_rotation(rad(3.0), 0.0, 0.0);
  EXPECT_GT((Rr.transpose() * Eigen::Vector3d(0, 0, 9.81)).y(), 0.0);  // left side up
  const Eigen::Vector3d o(rad(4.0), rad(-7.0), rad(30.0));
  EXPECT_LT((imu_mounting_offsets(imu_mounting_rotation(o(0), o(1), o(2))) - o).norm(), 1e-12);
  const ImuCorrection<double> c = ImuCorrection<double>::from_offsets(o, kBias);
  ImuSample<double> s;
  s.specific_force = c.rotation.transpose() * Eigen::Vector3d(1, 2, 3);
  s.angular_rate = c.rotation.transpose() * Eigen::Vector3d(0.1, 0.2, 0.3) + kBias;
  const ImuSample<double> b = c.to_body(s);
  EXPECT_LT((b.specific_force - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((b.angular_rate - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-12);
}

}  // namespace
}  // namespace calibration
}  // namespace lpv_tracker
