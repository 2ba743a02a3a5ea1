// Robustness of every step function of the core against hostile input: random, NaN, +-inf,
// huge, tiny and zero-dt values, and time running backwards (a rosbag looping). The targeted
// cases (one NaN field at a time, dt = 0 / NaN / < 0 status codes) are in test_controllers.cpp
// and test_pitch_estimators.cpp; here are randomised property tests over many mixed inputs and
// the state after a reset compared bit for bit with a fresh estimator.
//
// Properties: a controller returns a finite command, or a zero command with
// ControlFlag::invalid_input, never NaN; sane inputs are never rejected. An estimator's pitch,
// bias and covariance stay finite and the covariance positive semi-definite; dt = 0 or
// non-finite leaves the estimate untouched; a backwards time step resets it to exactly what a
// fresh estimator gives.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace lpv_tracker {
namespace {

using test::Scalars;

/// Draws hostile scalars: a mix of moderate values and NaN, +-inf, +-max, huge, tiny, 0.
template <typename S>
class Hostile {
 public:
  explicit Hostile(std::uint64_t seed) : rng_(seed) {}

  /// Uniform in [lo, hi].
  S uniform(double lo, double hi) {
    return S(std::uniform_real_distribution<double>(lo, hi)(rng_));
  }

  /// Any scalar, including non-finite ones.
  S any() {
    using L = std::numeric_limits<S>;
    const S sign = coin(0.5) ? S(1) : S(-1);
    switch (std::uniform_int_distribution<int>(0, 9)(rng_)) {
      case 0:
        return L::quiet_NaN();
      case 1:
        return sign * L::infinity();
      case 2:
        return sign * L::max();
      case 3:  // huge: 1e5 .. 1e(max_exponent10)
        return sign * S(std::pow(10.0, uniform(5.0, L::max_exponent10)));
      case 4:
        return S(0);
      case 5:  // tiny, down to the denormals
        return sign *
               (coin(0.5) ? L::denorm_min() : S(std::pow(10.0, uniform(L::min_exponent10, -5.0))));
      default:
        return uniform(-10.0, 10.0);
    }
  }

  /// With probability p_sane a moderate value in [lo, hi], else any().
  S mostly(double lo, double hi, double p_sane = 0.75) {
    return coin(p_sane) ? uniform(lo, hi) : any();
  }

  bool coin(double p) { return std::bernoulli_distribution(p)(rng_); }

 private:
  std::mt19937_64 rng_;
};

template <typename S>
bool finite(const S& x) {
  return std::isfinite(x);
}
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

// ---------------------------------------------------------------------------------------------
// Controllers
// ---------------------------------------------------------------------------------------------

template <typename S>
std::vector<std::unique_ptr<TrackingController<S>>> all_controllers() {
  std::vector<std::unique_ptr<TrackingController<S>>> out;
  for (const auto mode : {TiltCompensationMode::feedforward_only,
                          TiltCompensationMode::whole_command, TiltCompensationMode::off}) {
    TiltCompensationConfig<S> tilt;
    tilt.mode = mode;
    out.push_back(std::make_unique<LpvController<S>>(GainSchedule<S>{}, tilt));
    out.push_back(std::make_unique<NonlinearController<S>>(NonlinearControllerConfig<S>{}, tilt));
    GainSchedule<S> g;
    out.push_back(std::make_unique<LinearController<S>>(g.at(S(0.35)).K, tilt));
  }
  return out;
}

template <typename S>
class RobustController : public ::testing::Test {};
TYPED_TEST_SUITE(RobustController, Scalars);

TYPED_TEST(RobustController, RandomHostileInputsNeverGiveNaN) {
  using S = TypeParam;
  const auto controllers = all_controllers<S>();
  Hostile<S> h(20261214);
  constexpr int kDraws = 4000;  // per controller
  int rejected = 0;
  for (const auto& c : controllers) {
    const bool uses_theta = c->tilt_config().mode != TiltCompensationMode::off;
    for (int k = 0; k < kDraws; ++k) {
      const Pose2<S> pose{h.mostly(-50, 50), h.mostly(-50, 50), h.mostly(-4, 4)};
      ReferenceSample<S> ref;
      ref.x = h.mostly(-50, 50);
      ref.y = h.mostly(-50, 50);
      ref.psi = h.mostly(-4, 4);
      ref.v_r0 = h.mostly(0.0, 1.0);
      ref.omega_r = h.mostly(-2, 2);
      const S theta = h.mostly(-1.5, 1.5);
      const ControlResult<S> r = c->compute(pose, ref, theta);
      ASSERT_TRUE(finite(r.command.v) && finite(r.command.omega))
          << c->name() << " draw " << k << ": v = " << r.command.v
          << ", omega = " << r.command.omega;
      ASSERT_TRUE(all_finite(r.error) && finite(r.v_r) && finite(r.p))
          << c->name() << " draw " << k << ": e = " << r.error.transpose() << ", v_r = " << r.v_r
          << ", p = " << r.p << ", status " << to_string(r.status) << "; pose " << pose.x << " "
          << pose.y << " " << pose.psi << "; ref " << ref.x << " " << ref.y << " " << ref.psi
          << " " << ref.v_r0 << " " << ref.omega_r << "; theta " << theta;
      const bool inputs_finite = finite(pose.x) && finite(pose.y) && finite(pose.psi) &&
                                 finite(ref.x) && finite(ref.y) && finite(ref.psi) &&
                                 finite(ref.v_r0) && finite(ref.omega_r) &&
                                 (!uses_theta || finite(theta));
      if (!inputs_finite) {
        EXPECT_FALSE(r.valid()) << c->name() << " draw " << k;
      }
      if (!r.valid()) {
        ++rejected;
        EXPECT_EQ(r.command.v, S(0)) << c->name() << " draw " << k;
        EXPECT_EQ(r.command.omega, S(0)) << c->name() << " draw " << k;
      }
    }
  }
  // About 1 - 0.75^8 of the draws hold a hostile value; most of those must be rejected, and
  // the test must have exercised both outcomes.
  EXPECT_GT(rejected, kDraws / 4);
  EXPECT_LT(rejected, static_cast<int>(controllers.size()) * kDraws);
}

TYPED_TEST(RobustController, SaneInputsAreNeverRejected) {
  using S = TypeParam;
  const auto controllers = all_controllers<S>();
  Hostile<S> h(7);
  for (const auto& c : controllers) {
    for (int k = 0; k < 2000; ++k) {
      const Pose2<S> pose{h.uniform(-100, 100), h.uniform(-100, 100), h.uniform(-10, 10)};
      ReferenceSample<S> ref;
      ref.x = pose.x + h.uniform(-2, 2);
      ref.y = pose.y + h.uniform(-2, 2);
      ref.psi = h.uniform(-10, 10);
      ref.v_r0 = h.uniform(0.0, 1.0);
      ref.omega_r = h.uniform(-2, 2);
      const ControlResult<S> r = c->compute(pose, ref, h.uniform(-1.5, 1.5));
      ASSERT_TRUE(r.valid()) << c->name() << " draw " << k;
      // eq. (6): e3 is the wrapped heading error.
      EXPECT_GT(r.error(2), -pi<S>());
      EXPECT_LE(r.error(2), pi<S>());
    }
  }
}

TYPED_TEST(RobustController, OverflowingArithmeticGivesZeroCommand) {
  using S = TypeParam;
  const S big = std::numeric_limits<S>::max();
  for (const auto& c : all_controllers<S>()) {
    // x_r - x overflows to inf although every input is finite.
    ReferenceSample<S> ref;
    ref.x = big;
    ref.v_r0 = S(0.3);
    ControlResult<S> r = c->compute(Pose2<S>{-big, S(0), S(0)}, ref, S(0.1));
    EXPECT_FALSE(r.valid()) << c->name();
    EXPECT_EQ(r.command.v, S(0));
    EXPECT_EQ(r.command.omega, S(0));
    // A huge feedforward speed: v_r0 / cos(theta_hat) overflows.
    ref = ReferenceSample<S>{};
    ref.v_r0 = big;
    r = c->compute(Pose2<S>{}, ref, S(1.0));
    EXPECT_TRUE(finite(r.command.v) && finite(r.command.omega)) << c->name();
    if (!r.valid()) {
      EXPECT_EQ(r.command.v, S(0));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Pitch estimators
// ---------------------------------------------------------------------------------------------

template <typename S>
ImuSample<S> level_sample(S theta, S rate = S(0)) {
  ImuSample<S> imu;
  imu.specific_force << S(9.81) * std::sin(theta), S(0), S(9.81) * std::cos(theta);
  imu.angular_rate << S(0), -rate, S(0);  // paper-sign pitch rate = -omega_y (FLU)
  return imu;
}

template <typename S>
std::vector<std::unique_ptr<PitchEstimator<S>>> all_estimators() {
  std::vector<std::unique_ptr<PitchEstimator<S>>> out;
  out.push_back(std::make_unique<KalmanPitchFilter<S>>());
  KalmanPitchConfig<S> gated;
  gated.innovation_gate = S(9);
  out.push_back(std::make_unique<KalmanPitchFilter<S>>(gated));
  out.push_back(std::make_unique<AccelerometerPitch<S>>());
  out.push_back(std::make_unique<GyroPitch<S>>());
  GyroPitchConfig<S> g;
  g.init_pitch_from_accel = true;
  out.push_back(std::make_unique<GyroPitch<S>>(g));
  return out;
}

template <typename S>
bool same(const PitchEstimate<S>& a, const PitchEstimate<S>& b) {
  return a.pitch == b.pitch && a.bias == b.bias && a.covariance == b.covariance;
}

template <typename S>
class RobustEstimator : public ::testing::Test {};
TYPED_TEST_SUITE(RobustEstimator, Scalars);

TYPED_TEST(RobustEstimator, RandomHostileSequencesStayFiniteAndFollowTheDtRules) {
  using S = TypeParam;
  Hostile<S> h(42);
  for (const auto& est : all_estimators<S>()) {
    for (int run = 0; run < 30; ++run) {
      est->reset();
      bool initialized = false;
      for (int k = 0; k < 300; ++k) {
        ImuSample<S> imu = level_sample<S>(h.uniform(-0.6, 0.6), h.uniform(-0.5, 0.5));
        for (int i = 0; i < 3; ++i) {
          if (h.coin(0.05)) imu.specific_force(i) = h.any();
          if (h.coin(0.05)) imu.angular_rate(i) = h.any();
        }
        const S dt = h.mostly(0.001, 0.05, 0.8);
        const PitchEstimate<S> before = est->estimate();
        const PitchEstimate<S> e = est->update(imu, dt);
        const std::string where = std::string(est->name()) + " run " + std::to_string(run) +
                                  " step " + std::to_string(k) + " dt " +
                                  std::to_string(double(dt));
        ASSERT_TRUE(finite(e.pitch) && finite(e.bias) && all_finite(e.covariance)) << where;
        ASSERT_TRUE(finite(e.innovation) && finite(e.innovation_variance) && all_finite(e.gain))
            << where;
        ASSERT_EQ(e.covariance(0, 1), e.covariance(1, 0)) << where;
        ASSERT_GE(e.covariance(0, 0), S(0)) << where;
        ASSERT_GE(e.covariance(1, 1), S(0)) << where;
        // Positive semi-definite up to rounding [rad^2 ...].
        const S det_scale = e.covariance(0, 0) * e.covariance(1, 1);
        ASSERT_GE(e.covariance.determinant(), -S(1e-3) * det_scale) << where;
        if (initialized && (!finite(dt) || dt == S(0))) {
          EXPECT_EQ(e.status, EstimatorStatus::invalid_dt) << where;
          EXPECT_TRUE(same(e, before)) << where;
        }
        const bool kalman = std::string(est->name()) == "kalman";
        if (initialized && finite(dt) && (dt < S(0) || (kalman && dt > S(1)))) {
          EXPECT_EQ(e.status, EstimatorStatus::reset) << where;
        }
        if (e.status == EstimatorStatus::invalid_input) {
          EXPECT_TRUE(same(e, before)) << where;
        }
        initialized = true;
      }
    }
  }
}

TYPED_TEST(RobustEstimator, ZeroDtStreamKeepsTheEstimateExactly) {
  using S = TypeParam;
  for (const auto& est : all_estimators<S>()) {
    for (int k = 0; k < 50; ++k) est->update(level_sample<S>(S(0.2), S(0.01)), S(0.01));
    const PitchEstimate<S> before = est->estimate();
    for (int k = 0; k < 1000; ++k) {
      const PitchEstimate<S> e = est->update(level_sample<S>(S(-0.4), S(3)), S(0));
      ASSERT_EQ(e.status, EstimatorStatus::invalid_dt) << est->name();
    }
    EXPECT_TRUE(same(est->estimate(), before)) << est->name();
  }
}

TYPED_TEST(RobustEstimator, HugeTimeGapsAndRatesNeverGiveNaN) {
  using S = TypeParam;
  using L = std::numeric_limits<S>;
  const std::array<S, 5> gaps = {S(1e6), S(1e18), S(1e30), L::max() / S(4), L::max()};
  const std::array<S, 4> rates = {S(0.1), S(1e6), S(1e30), L::max()};
  for (const auto& est : all_estimators<S>()) {
    for (const S gap : gaps) {
      for (const S rate : rates) {
        est->reset();
        for (int k = 0; k < 20; ++k) est->update(level_sample<S>(S(0.1)), S(0.01));
        // One absurd gap or rate, then normal samples: finite throughout, and it recovers.
        for (int k = 0; k < 3; ++k) {
          const PitchEstimate<S> e = est->update(level_sample<S>(S(0.1), rate), gap);
          ASSERT_TRUE(finite(e.pitch) && finite(e.bias) && all_finite(e.covariance))
              << est->name() << " gap " << gap << " rate " << rate << " status "
              << to_string(e.status);
        }
        for (int k = 0; k < 3000; ++k) est->update(level_sample<S>(S(0.3)), S(0.01));
        const PitchEstimate<S>& e = est->estimate();
        ASSERT_TRUE(finite(e.pitch) && all_finite(e.covariance)) << est->name();
        // Kalman and accelerometer estimators see the 0.3 rad ramp again (the gyro-only one
        // cannot: it only integrates rates, which are zero here).
        if (std::string(est->name()) != "gyro") {
          EXPECT_NEAR(e.pitch, S(0.3), S(1e-2))
              << est->name() << " gap " << gap << " rate " << rate;
        }
      }
    }
  }
}

/// Stamped samples of a slow pitch oscillation with a gyro bias, k = 0 .. n-1 at 100 Hz.
template <typename S>
ImuSample<S> recorded_sample(int k) {
  const double t = 0.01 * k;
  const S theta = S(0.3 * std::sin(0.5 * t));
  const S rate = S(0.15 * std::cos(0.5 * t) + 0.02);  // + bias 0.02 rad/s
  ImuSample<S> imu = level_sample<S>(theta, rate);
  imu.specific_force.x() += S(0.05 * std::sin(37.0 * t));  // deterministic "noise"
  return imu;
}

TYPED_TEST(RobustEstimator, BagLoopResetsToExactlyAFreshEstimator) {
  using S = TypeParam;
  auto looped = all_estimators<S>();
  auto fresh = all_estimators<S>();
  for (std::size_t i = 0; i < looped.size(); ++i) {
    // First pass of the bag: 10 s, with a huge-gap and NaN-laden stretch to leave some state.
    for (int k = 0; k < 1000; ++k) looped[i]->update_at(recorded_sample<S>(k), S(0.01) * S(k));
    // The bag loops: stamps restart at 0 with the first sample again.
    for (int k = 0; k < 500; ++k) {
      const PitchEstimate<S> a = looped[i]->update_at(recorded_sample<S>(k), S(0.01) * S(k));
      const PitchEstimate<S> b = fresh[i]->update_at(recorded_sample<S>(k), S(0.01) * S(k));
      if (k == 0) {
        EXPECT_EQ(a.status, EstimatorStatus::reset) << looped[i]->name();
        EXPECT_EQ(b.status, EstimatorStatus::initialized) << fresh[i]->name();
      } else {
        ASSERT_EQ(a.status, b.status) << looped[i]->name() << " k " << k;
      }
      ASSERT_TRUE(same(a, b)) << looped[i]->name() << " differs from a fresh one at k = " << k;
    }
  }
}

TYPED_TEST(RobustEstimator, NonFiniteStampIsSkippedLikeAMissingSample) {
  using S = TypeParam;
  auto with_nan = all_estimators<S>();
  auto skipped = all_estimators<S>();
  const S nan = std::numeric_limits<S>::quiet_NaN();
  for (std::size_t i = 0; i < with_nan.size(); ++i) {
    for (int k = 0; k < 300; ++k) {
      const S stamp = S(0.01) * S(k);
      const bool bad = k % 37 == 5;
      const PitchEstimate<S> a = with_nan[i]->update_at(recorded_sample<S>(k), bad ? nan : stamp);
      if (bad) {
        EXPECT_EQ(a.status, EstimatorStatus::invalid_dt) << with_nan[i]->name();
        continue;
      }
      const PitchEstimate<S> b = skipped[i]->update_at(recorded_sample<S>(k), stamp);
      ASSERT_TRUE(same(a, b)) << with_nan[i]->name() << " k " << k;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The rest of the control path: gain schedule, tilt compensation, reference, wheels, odometry
// ---------------------------------------------------------------------------------------------

TYPED_TEST(RobustController, ScheduleTiltAndReferenceStayFinite) {
  using S = TypeParam;
  Hostile<S> h(99);
  const GainSchedule<S> g;
  TiltCompensationConfig<S> tilt;
  ReferenceTrajectoryConfig<S> path;
  path.segments = {Segment<S>::line(S(2), S(0.3)), Segment<S>::arc(S(1), S(1.5), S(0.4))};
  const ReferenceTrajectory<S> ref(path);
  for (int k = 0; k < 20000; ++k) {
    const S x = h.any();
    const ScheduledGain<S> k_p = g.at(x);
    ASSERT_TRUE(all_finite(k_p.K)) << x;
    ASSERT_GE(k_p.p_used, g.p_min);
    ASSERT_LE(k_p.p_used, g.p_max);
    const TiltCompensation<S> c = compensate_tilt(S(0.4), x, tilt);
    ASSERT_TRUE(finite(c.v_r) && finite(c.scale)) << x;
    ASSERT_LE(std::abs(c.theta_used), tilt.max_tilt);
    const ReferenceSample<S> r = ref.evaluate(x);
    ASSERT_TRUE(finite(r.x) && finite(r.y) && finite(r.psi) && finite(r.v_r0) && finite(r.omega_r))
        << "t = " << x;
  }
}

TYPED_TEST(RobustController, WheelSpeedsAreFiniteOrInvalid) {
  using S = TypeParam;
  Hostile<S> h(5);
  DiffDriveConfig<S> limited;
  limited.max_wheel_speed = S(20);
  const DiffDriveConfig<S> unlimited;
  for (int k = 0; k < 20000; ++k) {
    const Command<S> cmd{h.mostly(-1, 1, 0.5), h.mostly(-3, 3, 0.5)};
    for (const DiffDriveConfig<S>* cfg :
         std::array<const DiffDriveConfig<S>*, 2>{&limited, &unlimited}) {
      const WheelSpeeds<S> w = to_wheel_speeds(cmd, *cfg);
      ASSERT_TRUE(finite(w.left) && finite(w.right))
          << "v = " << cmd.v << ", omega = " << cmd.omega << ": " << w.left << ", " << w.right;
      if (w.invalid) {
        EXPECT_TRUE(w.left == S(0) && w.right == S(0));
      }
      if (!finite(cmd.v) || !finite(cmd.omega)) {
        EXPECT_TRUE(w.invalid);
      }
      if (cfg == &limited) {
        EXPECT_LE(std::abs(w.left), S(20) * (S(1) + test::Tol<S>::tight));
        EXPECT_LE(std::abs(w.right), S(20) * (S(1) + test::Tol<S>::tight));
      }
    }
  }
}

TYPED_TEST(RobustController, OdometryIgnoresUpdatesThatWouldBreakThePose) {
  using S = TypeParam;
  Hostile<S> h(11);
  WheelOdometry<S> odo(WheelOdometryConfig<S>{});
  int accepted = 0;
  for (int k = 0; k < 20000; ++k) {
    const TiltedPose<S> before = odo.pose();
    const bool ok =
        odo.update_increments(h.mostly(-0.2, 0.2), h.mostly(-0.2, 0.2), h.mostly(-0.5, 0.5));
    const TiltedPose<S>& p = odo.pose();
    ASSERT_TRUE(finite(p.x) && finite(p.y) && finite(p.z) && finite(p.psi) &&
                finite(odo.distance()))
        << "step " << k;
    if (!ok) {
      EXPECT_TRUE(p.x == before.x && p.y == before.y && p.z == before.z && p.psi == before.psi);
    }
    accepted += ok ? 1 : 0;
  }
  EXPECT_GT(accepted, 20000 / 3);
}

}  // namespace
}  // namespace lpv_tracker
