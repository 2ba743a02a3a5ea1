// One control step of each controller, one Kalman predict+update, one odometry-aided
// inclination update, one reference evaluation.
// Inputs change every iteration (and pass through DoNotOptimize) so nothing is constant-folded.
#include <benchmark/benchmark.h>

#include <lpv_tracker/lpv_tracker.hpp>

namespace {

using namespace lpv_tracker;

template <typename S>
ReferenceTrajectory<S> bench_reference() {
  ReferenceTrajectoryConfig<S> c;
  c.speed_transition_time = S(2);
  c.segments = {Segment<S>::line(S(4), S(0.3)), Segment<S>::arc(S(2), S(1.2), S(0.4)),
                Segment<S>::line(S(3), S(0.25)), Segment<S>::arc(S(1.5), S(-1.5), S(0.35)),
                Segment<S>::line(S(4), S(0.4))};
  return ReferenceTrajectory<S>(c);
}

template <typename Controller, typename S>
void run_controller(benchmark::State& state, const Controller& ctrl) {
  ReferenceSample<S> ref;
  ref.x = S(0.1);
  ref.y = S(0.02);
  ref.psi = S(0.05);
  ref.v_r0 = S(0.3);
  ref.omega_r = S(0.1);
  Pose2<S> pose{S(0), S(0), S(0)};
  S theta = S(0.3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(pose);
    benchmark::DoNotOptimize(theta);
    const ControlResult<S> r = ctrl.compute(pose, ref, theta);
    benchmark::DoNotOptimize(r);
    pose.x += S(1e-7);  // vary the input
  }
}

template <typename S>
void BM_LpvStep(benchmark::State& state) {
  const LpvController<S> c;
  run_controller<LpvController<S>, S>(state, c);
}
template <typename S>
void BM_NonlinearStep(benchmark::State& state) {
  const NonlinearController<S> c;
  run_controller<NonlinearController<S>, S>(state, c);
}
template <typename S>
void BM_LinearStep(benchmark::State& state) {
  const LinearController<S> c(GainSchedule<S>{}.at(S(0.35)).K);
  run_controller<LinearController<S>, S>(state, c);
}
// Through the virtual interface (how the apps call it).
void BM_LpvStepVirtual(benchmark::State& state) {
  const LpvController<double> lpv;
  const TrackingController<double>& c = lpv;
  run_controller<TrackingController<double>, double>(state, c);
}

template <typename S>
void BM_KalmanStep(benchmark::State& state) {
  KalmanPitchFilter<S> kf;
  ImuSample<S> imu;
  imu.specific_force << S(1.2), S(0.05), S(9.7);
  imu.angular_rate << S(0.01), S(-0.02), S(0.3);
  kf.update(imu, S(0.01));  // initialise
  S dt = S(0.01);
  for (auto _ : state) {
    benchmark::DoNotOptimize(imu);
    benchmark::DoNotOptimize(dt);
    const PitchEstimate<S>& e = kf.update(imu, dt);
    benchmark::DoNotOptimize(e);
    imu.angular_rate.y() += S(1e-9);
  }
}

// predict() + correct() directly (no input checks, no atan2 of eq. (21)).
void BM_KalmanPredictCorrect(benchmark::State& state) {
  KalmanPitchFilter<double> kf;
  double w = 0.01, y = 0.1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w);
    benchmark::DoNotOptimize(y);
    kf.predict(w, 0.01);
    benchmark::DoNotOptimize(kf.correct(y));
    y += 1e-9;
  }
}

/// A stream of IMU samples and wheel odometry of a robot driving S-curves on a 15 deg slope
/// (speed 0.2..0.5 m/s, turning +-0.6 rad/s; exact kinematics plus a little noise), 100 Hz.
struct InclinationStream {
  static constexpr int kSize = 4096;
  ImuSample<double> imu[kSize];
  OdometrySample<double> odo[kSize];

  InclinationStream() {
    const double dt = 0.01, slope = 0.26, g = 9.81, radius = 0.075;
    const Vector3<double> lever(0.10, 0.0, 0.035);
    double psi = 0, v_prev = 0.35;  // v(0): the stream starts in steady motion
    Vector3<double> w_prev = Vector3<double>::Zero();
    unsigned noise = 12345;
    auto jitter = [&noise]() {  // small deterministic noise in [-0.5, 0.5)
      noise = noise * 1664525u + 1013904223u;
      return double(noise >> 8) / double(1u << 24) - 0.5;
    };
    for (int k = 0; k < kSize; ++k) {
      const double t = k * dt;
      const double v = 0.35 + 0.15 * std::sin(0.5 * t);
      const Vector3<double> w(0, 0, 0.6 * std::sin(0.3 * t));
      psi += w.z() * dt;
      const Eigen::Matrix3d R = Eigen::AngleAxisd(slope, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Vector3<double> a =
          own_acceleration((v + v_prev) / 2, (v - v_prev) / dt, w,
                           Vector3<double>((w - w_prev) / dt), lever);
      imu[k].specific_force = a + R.transpose() * Vector3<double>(0, 0, g);
      imu[k].angular_rate = w;
      for (int i = 0; i < 3; ++i) {
        imu[k].specific_force(i) += 0.05 * jitter();
        imu[k].angular_rate(i) += 0.002 * jitter();
      }
      const double half = w.z() * 0.17 / radius;
      odo[k] = odometry_from_wheel_rates(v / radius - half, v / radius + half, radius);
      v_prev = v;
      w_prev = w;
    }
  }
};

// One odometry-aided inclination update (predict, own-acceleration removal, gated 3-axis
// gravity update) on a streamed realistic input; the status must be ok.
void BM_InclinationAidedUpdate(benchmark::State& state) {
  static const InclinationStream stream;
  InclinationFilter<double> f;
  f.update_with_odometry(stream.imu[0], stream.odo[0], 0.0);  // initialise
  int k = 1;
  for (auto _ : state) {
    const PitchEstimate<double>& e = f.update_with_odometry(stream.imu[k], stream.odo[k], 0.01);
    benchmark::DoNotOptimize(e);
    if (e.status != EstimatorStatus::ok) {
      state.SkipWithError("inclination update not ok");
      break;
    }
    if (++k == InclinationStream::kSize) {  // the stream is not periodic: start again, untimed
      state.PauseTiming();
      f.reset();
      f.update_with_odometry(stream.imu[0], stream.odo[0], 0.0);
      k = 1;
      state.ResumeTiming();
    }
  }
}

template <typename S>
void BM_ReferenceEvaluate(benchmark::State& state) {
  const ReferenceTrajectory<S> ref = bench_reference<S>();
  const S dt = S(0.0137);
  S t = S(0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(t);
    const ReferenceSample<S> r = ref.evaluate(t);
    benchmark::DoNotOptimize(r);
    t += dt;
    if (t > ref.duration()) t = S(0);
  }
}

void BM_WheelSpeeds(benchmark::State& state) {
  const DiffDriveConfig<double> cfg{0.1, 0.4, 8.0};
  Command<double> c{0.4, 0.7};
  for (auto _ : state) {
    benchmark::DoNotOptimize(c);
    benchmark::DoNotOptimize(to_wheel_speeds(c, cfg));
  }
}

BENCHMARK_TEMPLATE(BM_LpvStep, double);
BENCHMARK_TEMPLATE(BM_LpvStep, float);
BENCHMARK(BM_LpvStepVirtual);
BENCHMARK_TEMPLATE(BM_NonlinearStep, double);
BENCHMARK_TEMPLATE(BM_LinearStep, double);
BENCHMARK_TEMPLATE(BM_KalmanStep, double);
BENCHMARK_TEMPLATE(BM_KalmanStep, float);
BENCHMARK(BM_KalmanPredictCorrect);
BENCHMARK(BM_InclinationAidedUpdate);
BENCHMARK_TEMPLATE(BM_ReferenceEvaluate, double);
BENCHMARK(BM_WheelSpeeds);

}  // namespace

BENCHMARK_MAIN();
