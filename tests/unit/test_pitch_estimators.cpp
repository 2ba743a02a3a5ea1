#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

constexpr double kG = 9.81;  // [m/s^2]

/// FLU specific force of a robot at rest pitched by theta (nose up) and rolled by phi.
template <typename S>
Vector3<S> specific_force(S theta, S phi = S(0)) {
  return Vector3<S>(S(kG) * std::sin(theta), S(kG) * std::cos(theta) * std::sin(phi),
                    S(kG) * std::cos(theta) * std::cos(phi));
}

template <typename S>
class PitchTest : public ::testing::Test {};
TYPED_TEST_SUITE(PitchTest, Scalars);

// docs/design.md section 2: a_x = +g sin(theta) nose up, theta_a = atan2(a_x, sqrt(a_y^2 + a_z^2)).
TYPED_TEST(PitchTest, AccelerometerPitchPositiveWhenClimbing) {
  using S = TypeParam;
  EXPECT_GT(accelerometer_pitch(specific_force(S(0.2))), S(0));
  EXPECT_LT(accelerometer_pitch(specific_force(S(-0.2))), S(0));
  EXPECT_NEAR(accelerometer_pitch(Vector3<S>(S(0), S(0), S(kG))), S(0), Tol<S>::tight);
  for (S theta : {S(-1.2), S(-0.5), S(0.1), S(pi<S>() / S(6)), S(1.3)})
    for (S phi : {S(0), S(0.4), S(-1.0)})  // eq. (21) is independent of roll
      EXPECT_NEAR(accelerometer_pitch(specific_force(theta, phi)), theta, Tol<S>::loose);
  AccelerometerPitch<S> est;
  ImuSample<S> imu;
  imu.specific_force = specific_force(S(pi<S>() / S(6)));
  EXPECT_EQ(est.update(imu, S(0.01)).status, EstimatorStatus::initialized);
  EXPECT_NEAR(est.estimate().pitch, pi<S>() / S(6), Tol<S>::loose);
}

// eq. (22): a nose-up rotation is a negative FLU y rate and increases theta.
TYPED_TEST(PitchTest, GyroIntegratesNoseUpRate) {
  using S = TypeParam;
  GyroPitch<S> gyro;
  ImuSample<S> imu;
  imu.specific_force = specific_force(S(0));
  imu.angular_rate.y() = S(-0.1);  // [rad/s], nose up
  gyro.update(imu, S(0));          // first sample initialises
  for (int k = 0; k < 100; ++k) gyro.update(imu, S(0.01));
  EXPECT_NEAR(gyro.estimate().pitch, S(0.1), Tol<S>::loose);
  EXPECT_EQ(gyro.estimate().status, EstimatorStatus::ok);
}

/// Synthetic IMU stream on a pitch profile with a constant FLU gyro bias and white noise.
struct Synthetic {
  std::vector<double> t, theta;
  std::vector<ImuSample<double>> imu;
};

template <typename ThetaFn, typename RateFn>
Synthetic make_stream(ThetaFn theta_of, RateFn rate_of, double duration, double dt,
                      double gyro_bias_flu, double gyro_sigma, double accel_sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Synthetic s;
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt, th = theta_of(t);
    ImuSample<double> m;
    m.specific_force = specific_force(th);
    for (int i = 0; i < 3; ++i) m.specific_force(i) += accel_sigma * n01(rng);
    m.angular_rate.y() = -rate_of(t) + gyro_bias_flu + gyro_sigma * n01(rng);
    s.t.push_back(t);
    s.theta.push_back(th);
    s.imu.push_back(m);
  }
  return s;
}

// Constant slope, constant gyro bias, noise: the filter converges to the true pitch and bias
// from a wrong start (0 rad instead of 0.3 rad) and P stays symmetric positive definite.
TEST(KalmanPitch, ConvergesToTruePitchAndBias) {
  const double theta_true = 0.3, bias_flu = 0.02, dt = 0.01;  // [rad], [rad/s], [s]
  const Synthetic s = make_stream([&](double) { return theta_true; }, [](double) { return 0.0; },
                                  60.0, dt, bias_flu, 0.005, 0.2, 42u);
  KalmanPitchConfig<double> cfg;
  cfg.init_pitch_from_accel = false;
  KalmanPitchFilter<double> kf(cfg);
  double sum_e = 0, sum_b = 0;
  int n = 0, outside_4sigma = 0;
  for (std::size_t k = 0; k < s.imu.size(); ++k) {
    const auto est = kf.update(s.imu[k], dt);
    const Matrix2<double>& P = est.covariance;
    ASSERT_EQ(P(0, 1), P(1, 0)) << "k = " << k;
    ASSERT_GT(P(0, 0), 0.0);
    ASSERT_GT(P.determinant(), 0.0) << "k = " << k;
    if (s.t[k] >= 30.0) {
      const double e = est.pitch - theta_true;
      sum_e += e;
      sum_b += est.bias - (-bias_flu);  // paper-sign bias = -FLU bias
      outside_4sigma += std::abs(e) > 4 * std::sqrt(P(0, 0)) ? 1 : 0;
      ++n;
    }
  }
  const double pitch_tol = 0.005;  // [rad], mean error over the last 30 s
  const double bias_tol = 0.003;   // [rad/s], mean error over the last 30 s
  EXPECT_LT(std::abs(sum_e / n), pitch_tol);
  EXPECT_LT(std::abs(sum_b / n), bias_tol);
  EXPECT_LT(std::abs(kf.estimate().pitch - theta_true), 0.02);  // [rad] final
  EXPECT_LE(outside_4sigma, n / 1000);  // the reported sigma is not overconfident
}

// With q tuned for a truly constant bias (q = 1e-6 instead of the paper's 0.01, whose bias
// random walk makes the bias estimate noisy: sigma ~ 0.046 rad/s at steady state) the
// instantaneous bias estimate converges too.
TEST(KalmanPitch, SmallProcessNoiseConvergesInstantaneously) {
  const double theta_true = 0.3, bias_flu = 0.02, dt = 0.01;
  const Synthetic s = make_stream([&](double) { return theta_true; }, [](double) { return 0.0; },
                                  60.0, dt, bias_flu, 0.005, 0.2, 42u);
  KalmanPitchConfig<double> cfg;
  cfg.q = 1e-6;
  cfg.init_pitch_from_accel = false;
  KalmanPitchFilter<double> kf(cfg);
  double max_e_late = 0;
  for (std::size_t k = 0; k < s.imu.size(); ++k) {
    const auto est = kf.update(s.imu[k], dt);
    if (s.t[k] >= 30.0) max_e_late = std::max(max_e_late, std::abs(est.pitch - theta_true));
  }
  const auto& est = kf.estimate();
  const double bias_err = est.bias - (-bias_flu);
  EXPECT_LT(max_e_late, 0.01);           // [rad], whole last 30 s
  EXPECT_LT(std::abs(bias_err), 0.006);  // [rad/s], final
  EXPECT_LT(std::abs(bias_err), 4 * std::sqrt(est.covariance(1, 1)));
}

// The fused pitch beats accelerometer-only and gyro-only on a varying slope profile.
TEST(KalmanPitch, FusionBeatsSingleSensors) {
  const double dt = 0.01;
  auto theta_of = [](double t) { return 0.4 * std::sin(0.3 * t); };
  auto rate_of = [](double t) { return 0.12 * std::cos(0.3 * t); };
  const Synthetic s = make_stream(theta_of, rate_of, 60.0, dt, 0.02, 0.005, 0.2, 7u);
  KalmanPitchFilter<double> kf;
  AccelerometerPitch<double> acc;
  GyroPitch<double> gyro;
  std::vector<PitchEstimator<double>*> ests{&kf, &acc, &gyro};
  std::vector<double> sq(3, 0.0);
  for (std::size_t k = 0; k < s.imu.size(); ++k)
    for (std::size_t i = 0; i < 3; ++i) {
      const double e = ests[i]->update(s.imu[k], dt).pitch - s.theta[k];
      sq[i] += e * e;
    }
  for (double& v : sq) v = std::sqrt(v / s.imu.size());
  EXPECT_LT(sq[0], sq[1]) << "kalman " << sq[0] << " accel " << sq[1];
  EXPECT_LT(sq[0], sq[2]) << "kalman " << sq[0] << " gyro " << sq[2];
  EXPECT_LT(sq[0], 0.5 * sq[1]);  // and clearly so
}

// NEES / NIS: with data generated from the filter's own model (eqs. 23-25) the normalised
// errors have their chi-square means (2 and 1).
TEST(KalmanPitch, ConsistentOnItsOwnModel) {
  const double dt = 0.01, q = 0.01, r = 4e-4;
  std::mt19937 rng(123u);
  std::normal_distribution<double> n01(0.0, 1.0);
  double nees = 0, nis = 0;
  long n = 0;
  for (int run = 0; run < 40; ++run) {
    KalmanPitchConfig<double> cfg;
    cfg.q = q;
    cfg.r = r;
    KalmanPitchFilter<double> kf(cfg);
    // True initial state drawn from the filter's prior.
    Vector2<double> x(cfg.initial_pitch + std::sqrt(cfg.p0_pitch) * n01(rng),
                      cfg.initial_bias + std::sqrt(cfg.p0_bias) * n01(rng));
    kf.set_state(Vector2<double>(cfg.initial_pitch, cfg.initial_bias),
                 Vector2<double>(cfg.p0_pitch, cfg.p0_bias).asDiagonal());
    for (int k = 0; k < 500; ++k) {
      const double w = 0.1 * std::sin(0.01 * k);  // paper-sign gyro rate [rad/s]
      x(0) += dt * (w - x(1)) + std::sqrt(q * dt * dt / 2) * n01(rng);
      x(1) += std::sqrt(q * dt) * n01(rng);
      const double y = x(0) + std::sqrt(r) * n01(rng);
      kf.predict(w, dt);
      ASSERT_TRUE(kf.correct(y));
      const Vector2<double> e = x - kf.state();
      nees += e.dot(kf.covariance().inverse() * e);
      nis +=
          kf.estimate().innovation * kf.estimate().innovation / kf.estimate().innovation_variance;
      ++n;
    }
  }
  EXPECT_NEAR(nees / n, 2.0, 0.2);  // chi2(2) mean
  EXPECT_NEAR(nis / n, 1.0, 0.05);  // chi2(1) mean, ~5 sigma of the sample mean
}

// Joseph form equals the textbook (I - K H) P for the optimal gain.
TEST(KalmanPitch, JosephFormMatchesStandardUpdate) {
  KalmanPitchFilter<double> kf;
  Matrix2<double> P0;
  P0 << 0.02, 0.003, 0.003, 0.004;
  kf.set_state(Vector2<double>(0.1, 0.01), P0);
  kf.predict(0.05, 0.01);
  const Matrix2<double> Pm = kf.covariance();
  kf.correct(0.12);
  const Vector2<double> K = kf.estimate().gain;
  EXPECT_NEAR(kf.estimate().innovation_variance, Pm(0, 0) + kf.config().r, 1e-15);
  Matrix2<double> IKH = Matrix2<double>::Identity();
  IKH.col(0) -= K;
  EXPECT_LT((kf.covariance() - IKH * Pm).norm(), 1e-12);
}

// update()'s good path is written out for speed; it must give the bits of predict() followed by
// correct() (the paper's eqs. 23, 24 as written in those), sample by sample, and leave the
// rules to the checked path: with a gate, and across rejected, bad and time-jump samples.
TYPED_TEST(PitchTest, KalmanGoodPathIsBitIdenticalToPredictCorrect) {
  using S = TypeParam;
  const Synthetic s = make_stream([](double t) { return 0.25 * std::sin(0.4 * t); },
                                  [](double t) { return 0.1 * std::cos(0.4 * t); }, 30.0, 0.01,
                                  0.01, 0.005, 0.3, 7u);
  for (const int variant : {0, 1, 2}) {  // no gate, a gate, a gate and fast_atan2
    const double gate = variant == 0 ? 0.0 : 4.0;
    KalmanPitchConfig<S> cfg;
    cfg.innovation_gate = S(gate);
    cfg.fast_atan2 = variant == 2;
    auto theta_a = [&cfg](const Vector3<S>& a) {
      return cfg.fast_atan2 ? fast_atan2(a.x(), std::sqrt(a.y() * a.y() + a.z() * a.z()))
                            : accelerometer_pitch(a);
    };
    KalmanPitchFilter<S> fast(cfg), ref(cfg);
    std::size_t ok = 0, rejected = 0;
    for (std::size_t k = 0; k < s.imu.size(); ++k) {
      ImuSample<S> m;
      m.specific_force = s.imu[k].specific_force.template cast<S>();
      m.angular_rate = s.imu[k].angular_rate.template cast<S>();
      if (k % 97 == 50) m.specific_force.setZero();  // rejected: prediction only
      if (k % 151 == 75) m.specific_force.x() = std::numeric_limits<S>::infinity();  // rejected
      const S dt = k % 211 == 100 ? S(0) : S(0.01);  // invalid_dt
      const PitchEstimate<S> e = fast.update(m, dt);
      if (k == 0) {
        ref.update(m, dt);
        continue;
      }
      if (dt > S(0)) {
        ref.predict(paper_pitch_rate(m), dt);
        if (accelerometer_usable(m.specific_force, cfg.min_specific_force))
          ref.correct(theta_a(m.specific_force));
      }
      ok += e.status == EstimatorStatus::ok;
      rejected += e.status == EstimatorStatus::measurement_rejected;
      ASSERT_EQ(fast.state()(0), ref.state()(0)) << "k = " << k << " gate " << gate;
      ASSERT_EQ(fast.state()(1), ref.state()(1)) << "k = " << k;
      ASSERT_EQ(fast.covariance(), ref.covariance()) << "k = " << k;
      if (e.status == EstimatorStatus::ok) {
        ASSERT_EQ(e.innovation, ref.estimate().innovation) << "k = " << k;
        ASSERT_EQ(e.gain, ref.estimate().gain) << "k = " << k;
        ASSERT_EQ(e.innovation_variance, ref.estimate().innovation_variance) << "k = " << k;
        // What update() returns is what it publishes, and the state it keeps.
        ASSERT_EQ(e.pitch, fast.state()(0)) << "k = " << k;
        ASSERT_EQ(e.bias, fast.state()(1)) << "k = " << k;
        ASSERT_EQ(e.covariance, fast.covariance()) << "k = " << k;
        ASSERT_EQ(fast.estimate().pitch, e.pitch) << "k = " << k;
        ASSERT_EQ(fast.estimate().covariance, e.covariance) << "k = " << k;
        ASSERT_EQ(fast.estimate().gain, e.gain) << "k = " << k;
        ASSERT_TRUE(e.measurement_used) << "k = " << k;
      }
    }
    EXPECT_GT(ok, s.imu.size() * 8 / 10);
    EXPECT_GT(rejected, 45u);  // the zeroed and infinite samples (with the gate, outliers too)
  }
}

/// FNV-1a over the bits of every field of an estimate (not the struct's padding).
class EstimateHash {
 public:
  template <typename S>
  void add(const PitchEstimate<S>& e) {
    for (const S v : {e.pitch, e.bias, e.covariance(0, 0), e.covariance(1, 0), e.covariance(0, 1),
                      e.covariance(1, 1), e.innovation, e.innovation_variance, e.gain(0),
                      e.gain(1), e.roll})
      add_bytes(&v, sizeof v);
    const int flags[] = {int(e.measurement_used), int(e.status), int(e.slip)};
    add_bytes(flags, sizeof flags);
  }
  std::uint64_t value() const { return h_; }

 private:
  void add_bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 0x100000001b3ull;
  }
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};

template <typename S>
void expect_same_bits(const PitchEstimate<S>& a, const PitchEstimate<S>& b, std::size_t k) {
  EstimateHash ha, hb;
  ha.add(a);
  hb.add(b);
  ASSERT_EQ(ha.value(), hb.value()) << "k = " << k;
}

// The Kalman filter's outputs pinned to their bits: a stream made with integer and IEEE
// arithmetic only (no libm, no <random>; fast_atan2 for eq. (21)), with rejected, non-finite,
// zero, negative and too long steps, gyro faults and dropouts (coast), without and with a gate.
// The hashes were taken from the filter before its state moved into its estimate (commit
// 3701c53): a change of them is a change of results. estimate() and state()/covariance() must
// also be what update() returned, in every field, after every step.
TYPED_TEST(PitchTest, KalmanEstimateBitsArePinned) {
  using S = TypeParam;
  const bool is_float = std::is_same<S, float>::value;
  const std::uint64_t pinned[2] = {is_float ? 0x5d4adc131d1d9190ull : 0x17e0bb7d4bb58d9full,
                                    is_float ? 0x55ae20a9c7f53117ull : 0x44641e9b7096d1ceull};
  for (const int variant : {0, 1}) {
    KalmanPitchConfig<S> cfg;
    cfg.fast_atan2 = true;
    cfg.innovation_gate = variant == 0 ? S(0) : S(4);
    KalmanPitchFilter<S> kf(cfg);
    std::uint32_t lcg = 12345u;
    auto noise = [&lcg] {  // in [-1, 1)
      lcg = lcg * 1664525u + 1013904223u;
      return S(double(lcg >> 8) / double(1u << 23) - 1.0);
    };
    EstimateHash hash;
    int count[6] = {};  // steps by EstimatorStatus
    for (std::size_t k = 0; k < 3000; ++k) {
      // tan(theta / 2) on a triangle wave (|theta| < 0.5 rad), sin and cos from it.
      const S t = S(0.25) * (S(2) * std::abs(S(k % 800) / S(400) - S(1)) - S(1));
      const S sin_th = S(2) * t / (S(1) + t * t), cos_th = (S(1) - t * t) / (S(1) + t * t);
      const S nx = noise(), ny = noise(), nz = noise(), nw = noise();  // in this order
      ImuSample<S> m;
      m.specific_force =
          Vector3<S>(S(kG) * sin_th + S(0.3) * nx, S(0.2) * ny, S(kG) * cos_th + S(0.3) * nz);
      m.angular_rate = Vector3<S>(S(0), S(-0.01) + S(0.02) * nw, S(0));
      S dt = S(0.01);
      if (k % 97 == 50) m.specific_force.setZero();                                  // rejected
      if (k % 151 == 75) m.specific_force.x() = std::numeric_limits<S>::infinity();  // rejected
      if (k % 601 == 300) m.angular_rate.y() = std::numeric_limits<S>::infinity();   // invalid
      if (k % 211 == 100) dt = S(0);                                 // invalid_dt
      if (k % 307 == 150) dt = std::numeric_limits<S>::quiet_NaN();  // invalid_dt
      if (k % 401 == 200) dt = S(-0.5);                              // reset
      if (k % 503 == 250) dt = S(2);                                 // > max_dt: reset
      if (k % 257 == 128) kf.coast(S(0.3));                          // a dropout
      const PitchEstimate<S> e = kf.update(m, dt);
      hash.add(e);
      ++count[int(e.status)];
      expect_same_bits(kf.estimate(), e, k);
      ASSERT_EQ(kf.state()(0), e.pitch) << "k = " << k;
      ASSERT_EQ(kf.state()(1), e.bias) << "k = " << k;
      ASSERT_EQ(kf.covariance(), e.covariance) << "k = " << k;
    }
    EXPECT_GT(count[int(EstimatorStatus::ok)], 2500);
    EXPECT_GE(count[int(EstimatorStatus::initialized)], 1);
    EXPECT_GE(count[int(EstimatorStatus::reset)], 10);  // dt < 0 and dt > max_dt
    EXPECT_GE(count[int(EstimatorStatus::invalid_dt)], 20);
    EXPECT_GE(count[int(EstimatorStatus::invalid_input)], 4);
    EXPECT_GE(count[int(EstimatorStatus::measurement_rejected)], 45);
    EXPECT_EQ(hash.value(), pinned[variant])
        << std::hex << "0x" << hash.value() << " variant " << variant << " float " << is_float;
  }
}

// A finite but absurd gyro rate (a corrupted sample, 1e6 rad/s) is no measurement: every
// estimator that integrates the gyro keeps its estimate (invalid_input) instead of taking a
// 1e4 rad step; a rate within max_rate is taken (the default 100 rad/s; beyond it, a
// configured +infinity takes it).
TEST(PitchEstimators, AnAbsurdRateIsNotIntegrated) {
  ImuSample<double> imu;
  imu.specific_force = specific_force(0.17);
  ImuSample<double> spike = imu, fast = imu;
  spike.angular_rate.y() = -1e6;
  fast.angular_rate.y() = -50.0;  // 2900 deg/s: a real (fast) gyro sample
  KalmanPitchFilter<double> kf;
  GyroPitch<double> gyro;
  InclinationFilter<double> incl;
  PitchEstimator<double>* all[] = {&kf, &gyro, &incl};
  for (PitchEstimator<double>* e : all) {
    for (int k = 0; k < 50; ++k) e->update(imu, k ? 0.01 : 0.0);
    const PitchEstimate<double> before = e->estimate();
    EXPECT_EQ(e->update(spike, 0.01).status, EstimatorStatus::invalid_input) << e->name();
    EXPECT_EQ(e->estimate().pitch, before.pitch) << e->name();
    EXPECT_EQ(e->estimate().bias, before.bias) << e->name();
    const PitchEstimate<double> taken = e->update(fast, 0.01);
    EXPECT_NE(taken.status, EstimatorStatus::invalid_input) << e->name();
    EXPECT_GT(taken.pitch, before.pitch + 0.1) << e->name();  // 0.5 rad of gyro step, fused
  }
  KalmanPitchConfig<double> off;
  off.max_rate = std::numeric_limits<double>::infinity();
  KalmanPitchFilter<double> unbounded(off);
  for (int k = 0; k < 50; ++k) unbounded.update(imu, k ? 0.01 : 0.0);
  EXPECT_NE(unbounded.update(spike, 0.01).status, EstimatorStatus::invalid_input);
  off.max_rate = 0.0;
  EXPECT_THROW(KalmanPitchFilter<double>{off}, std::invalid_argument);
  GyroPitchConfig<double> g;
  g.max_rate = -1.0;
  EXPECT_THROW(GyroPitch<double>{g}, std::invalid_argument);
  InclinationFilterConfig<double> c;
  c.max_rate = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(InclinationFilter<double>{c}, std::invalid_argument);
}

TEST(KalmanPitch, TimeStepAndInputRules) {
  KalmanPitchFilter<double> kf;
  ImuSample<double> imu;
  imu.specific_force = specific_force(0.2);
  EXPECT_EQ(kf.update(imu, 0.01).status, EstimatorStatus::initialized);
  EXPECT_NEAR(kf.estimate().pitch, 0.2, 1e-12);  // initialised from theta_a
  EXPECT_EQ(kf.update(imu, 0.01).status, EstimatorStatus::ok);
  const PitchEstimate<double> before = kf.estimate();
  // dt = 0 or non-finite: estimate kept.
  EXPECT_EQ(kf.update(imu, 0.0).status, EstimatorStatus::invalid_dt);
  EXPECT_EQ(kf.update(imu, std::numeric_limits<double>::quiet_NaN()).status,
            EstimatorStatus::invalid_dt);
  EXPECT_EQ(kf.estimate().pitch, before.pitch);
  EXPECT_EQ(kf.estimate().covariance, before.covariance);
  // Non-finite gyro: estimate kept.
  ImuSample<double> bad = imu;
  bad.angular_rate.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(kf.update(bad, 0.01).status, EstimatorStatus::invalid_input);
  EXPECT_EQ(kf.estimate().pitch, before.pitch);
  // Non-finite or free-fall accelerometer: prediction only (covariance grows).
  bad = imu;
  bad.specific_force.x() = std::numeric_limits<double>::quiet_NaN();
  const auto pr = kf.update(bad, 0.01);
  EXPECT_EQ(pr.status, EstimatorStatus::measurement_rejected);
  EXPECT_FALSE(pr.measurement_used);
  EXPECT_GT(pr.covariance(0, 0), before.covariance(0, 0));
  bad.specific_force.setZero();
  EXPECT_EQ(kf.update(bad, 0.01).status, EstimatorStatus::measurement_rejected);
  EXPECT_TRUE(std::isfinite(kf.estimate().pitch));
  // dt < 0: time jumped back -> reset and re-initialise from this sample.
  imu.specific_force = specific_force(-0.1);
  EXPECT_EQ(kf.update(imu, -0.5).status, EstimatorStatus::reset);
  EXPECT_NEAR(kf.estimate().pitch, -0.1, 1e-12);
  EXPECT_NEAR(kf.estimate().covariance(1, 1), kf.config().p0_bias, 1e-15);
  // Stamped updates: a backwards stamp resets too.
  KalmanPitchFilter<double> k2;
  EXPECT_EQ(k2.update_at(imu, 10.0).status, EstimatorStatus::initialized);
  EXPECT_EQ(k2.update_at(imu, 10.01).status, EstimatorStatus::ok);
  EXPECT_EQ(k2.update_at(imu, 5.0).status, EstimatorStatus::reset);
}

TEST(KalmanPitch, InnovationGateRejectsOutlier) {
  KalmanPitchConfig<double> cfg;
  cfg.innovation_gate = 9.0;  // 3 sigma
  KalmanPitchFilter<double> kf(cfg);
  ImuSample<double> imu;
  imu.specific_force = specific_force(0.0);
  kf.update(imu, 0.01);
  for (int k = 0; k < 200; ++k) kf.update(imu, 0.01);
  imu.specific_force = specific_force(0.8);  // a 0.8 rad jump, far outside 3 sigma
  const auto est = kf.update(imu, 0.01);
  EXPECT_EQ(est.status, EstimatorStatus::measurement_rejected);
  EXPECT_GT(est.innovation * est.innovation, 9.0 * est.innovation_variance);
  EXPECT_NEAR(est.pitch, 0.0, 1e-3);
}

TEST(KalmanPitch, ValidationNamesTheField) {
  KalmanPitchConfig<double> cfg;
  cfg.r = 0;
  try {
    KalmanPitchFilter<double> kf(cfg);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("KalmanPitchConfig.r"), std::string::npos);
  }
}

// float instantiation follows the double filter closely.
TEST(KalmanPitch, FloatMatchesDouble) {
  const Synthetic s = make_stream([](double t) { return 0.2 * std::sin(0.5 * t); },
                                  [](double t) { return 0.1 * std::cos(0.5 * t); }, 20.0, 0.01,
                                  0.01, 0.005, 0.2, 3u);
  KalmanPitchFilter<double> kd;
  KalmanPitchFilter<float> kf;
  double max_diff = 0;
  for (const auto& m : s.imu) {
    ImuSample<float> mf;
    mf.specific_force = m.specific_force.cast<float>();
    mf.angular_rate = m.angular_rate.cast<float>();
    const double a = kd.update(m, 0.01).pitch;
    const double b = kf.update(mf, 0.01f).pitch;
    max_diff = std::max(max_diff, std::abs(a - b));
  }
  EXPECT_LT(max_diff, 1e-4);  // [rad]
}

}  // namespace
}  // namespace lpv_tracker::test
