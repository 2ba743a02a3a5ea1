// The step functions perform no heap allocation: Eigen's runtime malloc guard
// (EIGEN_RUNTIME_NO_MALLOC, defined for all unit-test TUs in test_support.hpp) plus a count of
// global operator new calls, which also catches std containers and strings.
#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

/// Runs f with both guards armed; returns the number of operator new calls.
template <typename F>
long allocations_in(F&& f) {
  const int asserts_before = eigen_assert_failures.load();
  Eigen::internal::set_is_malloc_allowed(false);
  const long news = count_allocations(f);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(eigen_assert_failures.load(), asserts_before) << "Eigen allocated";
  return news;
}

TEST(NoAllocation, CounterAndGuardWork) {
  // The instruments detect an allocation when there is one.
  EXPECT_GE(allocations_in([] { delete new int(3); }), 1);
  const int before = eigen_assert_failures.load();
  Eigen::internal::set_is_malloc_allowed(false);
  {
    Eigen::VectorXd v(16);
    v.setZero();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(eigen_assert_failures.load(), before);
  eigen_assert_failures = before;
}

template <typename S>
void exercise_step_functions() {
  ReferenceTrajectoryConfig<S> rc;
  rc.segments = {Segment<S>::line(S(3), S(0.3)), Segment<S>::arc(S(1), S(1.5), S(0.4)),
                 Segment<S>::line(S(2), S(0.25))};
  const ReferenceTrajectory<S> ref(rc);
  const LpvController<S> lpv;
  const NonlinearController<S> nl;
  const LinearController<S> lin(GainSchedule<S>{}.at(S(0.35)).K);
  TiltCompensationConfig<S> body_rate;
  body_rate.body_rate = true;
  const LpvController<S> lpv_body({}, body_rate);
  const std::vector<const TrackingController<S>*> ctrls{&lpv, &nl, &lin};
  KalmanPitchFilter<S> kf;
  AccelerometerPitch<S> acc;
  GyroPitch<S> gyro;
  InclinationFilter<S> incl;
  ImuSampleTiming<S> timing;
  CommandLimits<S> limits;
  limits.linear = {true, S(-0.5), S(0.8), true, S(-2), S(1), true, S(20)};
  limits.angular = {true, S(-2), S(2), true, S(-4), S(4), false, S(0)};
  CommandLimiter<S> limiter(limits);
  SlopeGovernor<S> governor(SlopeGovernorConfig<S>{});
  WheelSlopeDelay<S> wheel_slope;
  const std::vector<PitchEstimator<S>*> ests{&kf, &acc, &gyro, &incl};
  const DiffDriveConfig<S> dd{S(0.1), S(0.4), S(8)};
  ImuSample<S> imu;
  imu.specific_force << S(1.2), S(0.1), S(9.7);
  imu.angular_rate << S(0.01), S(-0.02), S(0.3);
  TiltedPose<S> pose{S(0.1), S(-0.1), S(0), S(0.05)};
  S sink = S(0);
  const long news = allocations_in([&] {
    for (int k = 0; k < 500; ++k) {
      const S t = S(k) * S(0.02);
      const ReferenceSample<S> r = ref.evaluate(t);
      S theta = S(0);
      for (PitchEstimator<S>* e : ests) theta = e->update(imu, S(0.01)).pitch;
      for (const TrackingController<S>* c : ctrls) {
        const ControlResult<S> out = c->compute(planar(pose), r, theta);
        const WheelSpeeds<S> w = to_wheel_speeds(out.command, dd);
        sink += w.left + w.right + out.error.sum();
      }
      const ControlResult<S> out = lpv.compute(planar(pose), r, theta);
      const LimitedCommand<S> lim = limiter.limit(
          Command<S>{out.command.v * S(k % 7), out.command.omega * S(k % 5)}, S(0.02));
      sink += lim.command.v + lim.command.omega + S(lim.flags.bits());
      pose = step_tilted(pose, out.command, theta, S(0.02));
      const ControlResult<S> body = lpv_body.compute_body_rate(planar(pose), r, theta, S(0.2));
      sink += step_tilted_body_rate(pose, body.command, theta, S(0.2), S(0.02)).psi;
      sink += error_dynamics_body_rate(body.error, body.command, r.v_r0, r.omega_r, theta, S(0.2))
                  .sum();
      kf.predict(S(0.01), S(0.01));
      kf.correct(S(0.1));
      // a 0.1 s dropout every 50 samples
      const ImuSampleInterval<S> in = timing.next(t + (k % 50 == 0 ? S(0.1) : S(0)));
      kf.coast(in.gap);
      incl.coast(in.gap);
      // odometry-aided, with a wheel speed that slips every 40 samples
      const OdometrySample<S> odo =
          odometry_from_wheel_rates(S(4) + S(k % 40 == 0 ? 30 : 0), S(4.4), S(0.075));
      sink += incl.update_with_odometry(imu, odo, in.dt_rate).roll + incl.nis();
      sink += own_acceleration(S(0.3), S(0.1), imu.angular_rate, imu.angular_rate,
                               Vector3<S>(S(0.1), S(0), S(0.03)))
                  .sum();
      sink += in.dt_rate;
      sink += compensate_tilt(r.v_r0, theta, TiltCompensationConfig<S>{}).v_r;
      sink += governor.step(ref, S(k % 3) * S(0.3), S(0.02)).sample.v_r0;  // up to 34 deg
      sink += wheel_slope.update(S(0.006) * S(k % 4 == 3 ? -1 : 1), theta);  // wraps the ring
      sink += tracking_error(planar(pose), r).norm() + wrap_angle(t * S(5));
      sink += closed_loop_matrix(r.v_r0, r.omega_r, GainSchedule<S>{}.at(r.v_r0).K).trace();
    }
    // Invalid-input paths too.
    const S nan = std::numeric_limits<S>::quiet_NaN();
    sink += lpv.compute(Pose2<S>{nan, S(0), S(0)}, ref.evaluate(S(1)), S(0)).command.v;
    sink += limiter.limit(Command<S>{nan, S(1)}, S(0.02)).command.v;
    sink += limiter.limit(Command<S>{S(1), S(1)}, nan).command.omega;
    ImuSample<S> bad = imu;
    bad.angular_rate.y() = nan;
    sink += kf.update(bad, S(0.01)).pitch + kf.update(imu, nan).pitch + kf.update(imu, S(-1)).pitch;
    sink += incl.update(bad, S(0.01)).pitch + incl.update(imu, nan).pitch +
            incl.update(imu, S(-1)).pitch;
  });
  EXPECT_EQ(news, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(NoAllocation, StepFunctionsDouble) {
  exercise_step_functions<double>();
}
TEST(NoAllocation, StepFunctionsFloat) {
  exercise_step_functions<float>();
}

}  // namespace
}  // namespace lpv_tracker::test
