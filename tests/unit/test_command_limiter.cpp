// CommandLimiter (command_limiter.hpp): off by default (the command passes bit for bit), each
// limit, the curvature rule, jerk, NaN input and the flags. No allocation: test_no_allocation.
#include "test_support.hpp"

#include <limits>
#include <random>

namespace lpv_tracker::test {
namespace {

constexpr double kDt = 0.01;  // [s]
constexpr double kEps = 1e-12;

AxisLimits<double> velocity(double lo, double hi) {
  AxisLimits<double> a;
  a.has_velocity_limits = true;
  a.min_velocity = lo;
  a.max_velocity = hi;
  return a;
}

AxisLimits<double> with_acceleration(AxisLimits<double> a, double lo, double hi) {
  a.has_acceleration_limits = true;
  a.min_acceleration = lo;
  a.max_acceleration = hi;
  return a;
}

AxisLimits<double> with_jerk(AxisLimits<double> a, double j) {
  a.has_jerk_limits = true;
  a.max_jerk = j;
  return a;
}

TEST(CommandLimiter, OffByDefaultPassesTheCommandUnchanged) {
  CommandLimiter<double> lim;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-100.0, 100.0);
  for (int k = 0; k < 1000; ++k) {
    const Command<double> c{d(rng), d(rng)};
    const LimitedCommand<double> out = lim.limit(c, kDt);
    EXPECT_EQ(out.command.v, c.v);
    EXPECT_EQ(out.command.omega, c.omega);
    EXPECT_TRUE(out.flags.empty());
  }
}

TEST(CommandLimiter, VelocityLimitScalesBothAxesKeepingTheCurvature) {
  CommandLimits<double> l;
  l.linear = velocity(-0.2, 0.5);
  l.angular = velocity(-1.0, 1.0);
  CommandLimiter<double> lim(l);
  LimitedCommand<double> out = lim.limit({2.0, 1.0}, kDt);  // v saturates
  EXPECT_NEAR(out.command.v, 0.5, kEps);
  EXPECT_NEAR(out.command.omega, 0.25, kEps);
  EXPECT_TRUE(out.flags.has(ControlFlag::velocity_limited));
  out = lim.limit({0.3, -3.0}, kDt);  // omega saturates
  EXPECT_NEAR(out.command.omega, -1.0, kEps);
  EXPECT_NEAR(out.command.v, 0.1, kEps);
  out = lim.limit({-1.0, 1.0}, kDt);  // min_velocity (reversing)
  EXPECT_NEAR(out.command.v, -0.2, kEps);
  EXPECT_NEAR(out.command.omega, 0.2, kEps);
  out = lim.limit({0.4, 0.8}, kDt);  // within: unchanged, not flagged
  EXPECT_EQ(out.command.v, 0.4);
  EXPECT_EQ(out.command.omega, 0.8);
  EXPECT_TRUE(out.flags.empty());
}

TEST(CommandLimiter, AccelerationLimitRampsAlongTheCurvature) {
  CommandLimits<double> l;
  l.linear = with_acceleration({}, -2.0, 1.0);
  CommandLimiter<double> lim(l);
  // from rest towards (0.5 m/s, 1 rad/s): 0.01 m/s per step, omega twice that
  for (int k = 1; k <= 50; ++k) {
    const LimitedCommand<double> out = lim.limit({0.5, 1.0}, kDt);
    EXPECT_NEAR(out.command.v, 0.01 * k, 1e-9) << k;
    EXPECT_NEAR(out.command.omega, 2.0 * out.command.v, 1e-9) << k;  // curvature kept
    EXPECT_EQ(out.flags.has(ControlFlag::acceleration_limited), k < 50) << k;
  }
  // braking at min_acceleration: 0.02 m/s per step
  const LimitedCommand<double> out = lim.limit({0.0, 0.0}, kDt);
  EXPECT_NEAR(out.command.v, 0.48, 1e-9);
  EXPECT_NEAR(out.command.omega, 0.96, 1e-9);
  EXPECT_TRUE(out.flags.has(ControlFlag::acceleration_limited));
}

TEST(CommandLimiter, AngularAccelerationLimitScalesTheLinearChangeToo) {
  CommandLimits<double> l;
  l.angular = with_acceleration({}, -1.0, 1.0);
  CommandLimiter<double> lim(l);
  const LimitedCommand<double> out = lim.limit({0.1, 5.0}, kDt);
  EXPECT_NEAR(out.command.omega, 0.01, kEps);
  EXPECT_NEAR(out.command.v, 0.1 * 0.01 / 5.0, kEps);
  EXPECT_TRUE(out.flags.has(ControlFlag::acceleration_limited));
}

TEST(CommandLimiter, JerkLimitBoundsTheChangeOfAcceleration) {
  CommandLimits<double> l;
  l.linear = with_jerk(with_acceleration(velocity(-1.0, 1.0), -1.0, 1.0), 20.0);
  CommandLimiter<double> lim(l);
  double v_prev = 0.0, a_prev = 0.0;
  bool jerk_seen = false;
  for (int k = 0; k < 300; ++k) {
    const double target = k < 150 ? 0.8 : 0.0;
    const LimitedCommand<double> out = lim.limit({target, 0.0}, kDt);
    const double a = (out.command.v - v_prev) / kDt;
    EXPECT_LE(std::abs(a), 1.0 + 1e-9) << k;
    if (!out.flags.has(ControlFlag::velocity_limited)) {
      EXPECT_LE(std::abs(a - a_prev), 20.0 * kDt + 1e-9) << k;
    }
    EXPECT_LE(std::abs(out.command.v), 1.0) << k;
    jerk_seen = jerk_seen || out.flags.has(ControlFlag::jerk_limited);
    v_prev = out.command.v;
    a_prev = a;
  }
  EXPECT_TRUE(jerk_seen);
  EXPECT_NEAR(v_prev, 0.0, 1e-6);  // came to rest
  // the first step from rest: acceleration at most max_jerk * dt
  CommandLimiter<double> fresh(l);
  const LimitedCommand<double> first = fresh.limit({0.8, 0.0}, kDt);
  EXPECT_NEAR(first.command.v, 20.0 * kDt * kDt, kEps);
  EXPECT_TRUE(first.flags.has(ControlFlag::jerk_limited));
}

TEST(CommandLimiter, NonFiniteInputIsALimitedStopNeverNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CommandLimits<double> l;
  l.linear = with_acceleration(velocity(-0.5, 0.5), -1.0, 1.0);
  l.angular = with_acceleration(velocity(-2.0, 2.0), -4.0, 4.0);
  CommandLimiter<double> lim(l);
  for (int k = 0; k < 100; ++k) lim.limit({0.5, 0.5}, kDt);
  ASSERT_NEAR(lim.last().v, 0.5, 1e-9);
  for (const Command<double> bad : {Command<double>{nan, 0.1}, Command<double>{0.1, inf},
                                    Command<double>{-inf, nan}}) {
    const Command<double> before = lim.last();
    const LimitedCommand<double> out = lim.limit(bad, kDt);
    EXPECT_TRUE(std::isfinite(out.command.v) && std::isfinite(out.command.omega));
    EXPECT_TRUE(out.flags.has(ControlFlag::invalid_input));
    EXPECT_LE(std::abs(out.command.v), std::abs(before.v));  // towards zero
    EXPECT_LE(std::abs(out.command.v - before.v), 1.0 * kDt + 1e-12);
  }
  // no limits: a non-finite command becomes zero at once
  CommandLimiter<double> off;
  const LimitedCommand<double> z = off.limit({nan, nan}, kDt);
  EXPECT_EQ(z.command.v, 0.0);
  EXPECT_EQ(z.command.omega, 0.0);
  // dt non-finite, zero or negative: the previous command again
  for (double dt : {nan, 0.0, -1.0, inf}) {
    const Command<double> before = lim.last();
    const LimitedCommand<double> out = lim.limit({0.5, 0.5}, dt);
    EXPECT_EQ(out.command.v, before.v);
    EXPECT_EQ(out.command.omega, before.omega);
  }
}

TEST(CommandLimiter, RandomCommandsNeverBreakTheVelocityAndAccelerationLimits) {
  CommandLimits<double> l;
  l.linear = with_jerk(with_acceleration(velocity(-0.3, 0.8), -2.0, 1.0), 30.0);
  l.angular = with_acceleration(velocity(-2.0, 2.0), -5.0, 5.0);
  CommandLimiter<double> lim(l);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1e3, 1e3);
  std::uniform_real_distribution<double> dt(0.001, 0.05);
  Command<double> prev{};
  for (int k = 0; k < 20000; ++k) {
    const double h = dt(rng);
    const double scale = std::pow(10.0, double(k % 7) - 4);  // tiny to huge commands
    const LimitedCommand<double> out = lim.limit({d(rng) * scale, d(rng) * scale}, h);
    const Command<double>& u = out.command;
    ASSERT_TRUE(u.v >= -0.3 && u.v <= 0.8) << k << " v " << u.v;
    ASSERT_TRUE(u.omega >= -2.0 && u.omega <= 2.0) << k << " omega " << u.omega;
    ASSERT_GE(u.v - prev.v, -2.0 * h * (1 + 1e-12) - 1e-15) << k;
    ASSERT_LE(u.v - prev.v, 1.0 * h * (1 + 1e-12) + 1e-15) << k;
    ASSERT_LE(std::abs(u.omega - prev.omega), 5.0 * h * (1 + 1e-12) + 1e-15) << k;
    prev = u;
  }
}

TEST(CommandLimiter, ConstantTargetKeepsItsCurvatureWhileRampingAndSaturating) {
  CommandLimits<double> l;
  l.linear = with_acceleration(velocity(-0.5, 0.5), -1.0, 1.0);
  l.angular = with_acceleration(velocity(-1.5, 1.5), -3.0, 3.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-20.0, 20.0);
  for (int trial = 0; trial < 50; ++trial) {
    CommandLimiter<double> lim(l);
    const Command<double> target{d(rng), d(rng)};
    const double curvature = target.omega / target.v;
    for (int k = 0; k < 200; ++k) {
      const Command<double> u = lim.limit(target, kDt).command;
      if (std::abs(u.v) > 1e-9) {
        ASSERT_NEAR(u.omega / u.v, curvature, 1e-6 * std::abs(curvature) + 1e-9)
            << trial << " " << k;
      }
    }
  }
}

TEST(CommandLimiter, ValidateNamesTheBadField) {
  CommandLimits<double> l;
  l.linear = velocity(0.1, 0.5);  // min_velocity > 0
  EXPECT_THROW(
      {
        try {
          CommandLimiter<double> lim(l);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "CommandLimits.linear.x.min_velocity: must be finite and <= 0");
          throw;
        }
      },
      std::invalid_argument);
  l = {};
  l.angular = with_jerk({}, std::numeric_limits<double>::quiet_NaN());
  EXPECT_THROW(CommandLimiter<double>{l}, std::invalid_argument);
  l = {};
  l.angular.max_velocity = -1.0;  // not enabled: not checked
  EXPECT_NO_THROW(CommandLimiter<double>{l});
}

TEST(ControlFlags, SetHasBitsAndNames) {
  ControlFlags f;
  EXPECT_TRUE(f.empty());
  EXPECT_EQ(to_string(f), "ok");
  f.set(ControlFlag::tilt_clamped);
  f |= ControlFlag::velocity_limited;
  f.set(ControlFlag::invalid_input, false);
  EXPECT_TRUE(f.has(ControlFlag::tilt_clamped));
  EXPECT_FALSE(f.has(ControlFlag::invalid_input));
  EXPECT_EQ(f.bits(), 4u | 8u);
  EXPECT_EQ(to_string(f), "tilt_clamped|velocity_limited");
  f.set(ControlFlag::tilt_clamped, false);  // clears it, and only it
  EXPECT_EQ(f, ControlFlags(ControlFlag::velocity_limited));
  f.set(ControlFlag::tilt_clamped);
  // the bit values TrackingStatus.status and trace.csv carry
  EXPECT_EQ(ControlFlags(ControlFlag::invalid_input).bits(), 1u);
  EXPECT_EQ(ControlFlags(ControlFlag::parameter_clamped).bits(), 2u);
  EXPECT_EQ(ControlFlags(ControlFlag::acceleration_limited).bits(), 16u);
  EXPECT_EQ(ControlFlags(ControlFlag::jerk_limited).bits(), 32u);
}

}  // namespace
}  // namespace lpv_tracker::test
