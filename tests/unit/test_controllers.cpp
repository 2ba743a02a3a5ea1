#include <memory>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

/// Lines and arcs with base speeds chosen so that v_r0 / cos(pi/6) stays inside [0.2, 0.5].
template <typename S>
ReferenceTrajectory<S> sloped_reference() {
  ReferenceTrajectoryConfig<S> c;
  c.speed_transition_time = S(2);
  c.segments = {Segment<S>::line(S(4), S(0.3)), Segment<S>::arc(S(2), S(1.2), S(0.4)),
                Segment<S>::line(S(3), S(0.25)), Segment<S>::arc(S(1.5), S(-1.5), S(0.35)),
                Segment<S>::line(S(4), S(0.4))};
  return ReferenceTrajectory<S>(c);
}

template <typename S>
std::vector<std::unique_ptr<TrackingController<S>>> all_controllers(
    TiltCompensationConfig<S> tilt = {}) {
  std::vector<std::unique_ptr<TrackingController<S>>> v;
  v.push_back(std::make_unique<LpvController<S>>(GainSchedule<S>{}, tilt));
  v.push_back(std::make_unique<NonlinearController<S>>(NonlinearControllerConfig<S>{}, tilt));
  // The fixed linear gain: the schedule evaluated at one operating point, 0.35 m/s.
  v.push_back(std::make_unique<LinearController<S>>(GainSchedule<S>{}.at(S(0.35)).K, tilt));
  return v;
}

template <typename S>
class ControllerTest : public ::testing::Test {};
TYPED_TEST_SUITE(ControllerTest, Scalars);

// Closed loop on eq. (5) with a +pi/6 slope, from a pose offset of (-0.2 m, +0.3 m, +0.3 rad):
// every controller drives the errors to (numerically) zero.
TYPED_TEST(ControllerTest, ClosedLoopOnSlopeFromOffset) {
  using S = TypeParam;
  const auto ref = sloped_reference<S>();
  const ReferenceSample<S> r0 = ref.evaluate(S(0));
  const Pose2<S> start{r0.x - S(0.2), r0.y + S(0.3), r0.psi + S(0.3)};
  const S slope = pi<S>() / S(6);
  const S e_pos_final = S(1e-3);         // [m]
  const S e_psi_final = S(1e-3);         // [rad]
  const S e2_after_transient = S(5e-3);  // [m], after 15 s
  for (const auto& c : all_controllers<S>()) {
    const auto res = run_closed_loop<S>(
        *c, ref, start, [&](S) { return slope; }, ref.duration(), S(0.01), S(15));
    EXPECT_FALSE(res.any_invalid) << c->name();
    EXPECT_LT(std::abs(res.final_error(0)), e_pos_final) << c->name();
    EXPECT_LT(std::abs(res.final_error(1)), e_pos_final) << c->name();
    EXPECT_LT(std::abs(res.final_error(2)), e_psi_final) << c->name();
    EXPECT_LT(res.max_abs_e2_after_transient, e2_after_transient) << c->name();
  }
}

// Starting on the reference with perfect pitch, compensated feedforward keeps the errors at the
// discretisation level while the slope changes between 0, +pi/6 and -pi/6.
TYPED_TEST(ControllerTest, CompensationKeepsGroundSpeedOnVaryingSlope) {
  using S = TypeParam;
  const auto ref = sloped_reference<S>();
  const ReferenceSample<S> r0 = ref.evaluate(S(0));
  auto theta_of = [](S t) {
    const S a = pi<S>() / S(6);
    return t < S(10) ? a * std::min(t / S(5), S(1)) : (t < S(25) ? -a : S(0));
  };
  for (auto mode : {TiltCompensationMode::feedforward_only, TiltCompensationMode::whole_command}) {
    TiltCompensationConfig<S> tilt;
    tilt.mode = mode;
    for (const auto& c : all_controllers<S>(tilt)) {
      const auto res = run_closed_loop<S>(*c, ref, Pose2<S>{r0.x, r0.y, r0.psi}, theta_of,
                                          ref.duration(), S(0.01), S(0));
      EXPECT_LT(res.max_abs_e2_after_transient, S(1e-3)) << c->name();  // [m]
      EXPECT_LT(std::abs(res.final_error(0)), S(1e-3)) << c->name();    // [m]
    }
  }
}

// Without compensation a constant slope leaves the analytic along-track lag
// e1 = v_r0 (1 - cos theta) / (k1 cos theta) (equilibrium of eq. (7) with ground speed
// v cos theta); with compensation the lag vanishes.
TEST(Controllers, UncompensatedSlopeLeavesAnalyticLag) {
  ReferenceTrajectoryConfig<double> c;
  c.segments = {Segment<double>::line(10.0, 0.3)};
  const ReferenceTrajectory<double> ref(c);
  const double theta = pi<double>() / 6;
  TiltCompensationConfig<double> off;
  off.mode = TiltCompensationMode::off;
  const double k1_lpv = 2.85;
  const double k1_nl = 2 * 0.6 * std::sqrt(40.0 * 0.3 * 0.3);
  const LpvController<double> lpv({}, off);
  const NonlinearController<double> nl({}, off);
  for (auto [ctrl, k1] :
       {std::pair<const TrackingController<double>*, double>{&lpv, k1_lpv}, {&nl, k1_nl}}) {
    const auto res = run_closed_loop<double>(
        *ctrl, ref, Pose2<double>{}, [&](double) { return theta; }, 25.0, 0.01, 10.0);
    const double expect = 0.3 * (1 - std::cos(theta)) / (k1 * std::cos(theta));
    EXPECT_NEAR(res.final_error(0), expect, 0.01 * expect) << ctrl->name();
  }
  const LpvController<double> comp;  // feedforward_only
  const auto res = run_closed_loop<double>(
      comp, ref, Pose2<double>{}, [&](double) { return theta; }, 25.0, 0.01, 10.0);
  EXPECT_LT(std::abs(res.final_error(0)), 1e-9);
}

// The LPV law, eq. (8), evaluated by hand.
TEST(Controllers, LpvLawByHand) {
  const LpvController<double> c;
  const Pose2<double> pose{0.0, 0.0, 0.0};
  ReferenceSample<double> ref;
  ref.x = 0.1;
  ref.y = -0.05;
  ref.psi = 0.2;
  ref.v_r0 = 0.3;
  ref.omega_r = 0.15;
  const double theta = 0.25;
  const auto r = c.compute(pose, ref, theta);
  ASSERT_TRUE(r.ok());
  const double vr = 0.3 / std::cos(theta);
  const Matrix23<double> K = paper_K0<double>() + vr * paper_K1<double>();
  const Vector3<double> e(0.1, -0.05, 0.2);
  EXPECT_NEAR(r.v_r, vr, 1e-15);
  EXPECT_NEAR(r.p, vr, 1e-15);
  EXPECT_LT((r.error - e).norm(), 1e-15);
  EXPECT_NEAR(r.command.v, vr * std::cos(0.2) + K.row(0).dot(e), 1e-12);
  EXPECT_NEAR(r.command.omega, 0.15 + K.row(1).dot(e), 1e-12);
  // whole_command: flat law with p = v_r0, then v / cos(theta).
  TiltCompensationConfig<double> whole;
  whole.mode = TiltCompensationMode::whole_command;
  const LpvController<double> w({}, whole);
  const auto rw = w.compute(pose, ref, theta);
  const Matrix23<double> K0 = paper_K0<double>() + 0.3 * paper_K1<double>();
  EXPECT_NEAR(rw.p, 0.3, 1e-15);
  EXPECT_NEAR(rw.command.v, (0.3 * std::cos(0.2) + K0.row(0).dot(e)) / std::cos(theta), 1e-12);
  EXPECT_NEAR(rw.command.omega, 0.15 + K0.row(1).dot(e), 1e-12);
}

// The nonlinear law of docs/design.md section 4 evaluated by hand, including the e3 = 0 branch.
TEST(Controllers, NonlinearLawByHand) {
  const NonlinearController<double> c;
  ReferenceSample<double> ref;
  ref.x = 0.1;
  ref.y = 0.04;
  ref.psi = -0.3;
  ref.v_r0 = 0.3;
  ref.omega_r = -0.2;
  const auto r = c.compute(Pose2<double>{}, ref, 0.0);
  const double k = 2 * 0.6 * std::sqrt(0.2 * 0.2 + 40 * 0.3 * 0.3);
  EXPECT_NEAR(r.command.v, 0.3 * std::cos(-0.3) + k * 0.1, 1e-12);
  EXPECT_NEAR(r.command.omega, -0.2 + 40 * 0.3 * (std::sin(-0.3) / -0.3) * 0.04 + k * -0.3, 1e-12);
  ref.psi = 0.0;
  const auto r0 = c.compute(Pose2<double>{}, ref, 0.0);
  EXPECT_NEAR(r0.command.omega, -0.2 + 40 * 0.3 * 0.04, 1e-12);
}

// Linearising the closed loop (controller + eq. (7)) at e = 0 gives A(p) - B K(p): the same
// matrix the region verifier checks, so the controller's signs match the design model.
TEST(Controllers, ClosedLoopJacobianIsDesignMatrix) {
  const LpvController<double> c;
  const double v_r0 = 0.33, w_r = 0.12, h = 1e-6;
  auto f = [&](const Vector3<double>& e) {
    // Place the robot so that its error to the reference at the origin is e (psi = -e3).
    const double psi = -e(2);
    const double x = -(std::cos(psi) * e(0) - std::sin(psi) * e(1));
    const double y = -(std::sin(psi) * e(0) + std::cos(psi) * e(1));
    ReferenceSample<double> ref;
    ref.v_r0 = v_r0;
    ref.omega_r = w_r;
    const auto r = c.compute(Pose2<double>{x, y, psi}, ref, 0.0);
    EXPECT_LT((r.error - e).norm(), 1e-12);
    return error_dynamics(r.error, r.command, v_r0, w_r);
  };
  Matrix3<double> J;
  for (int j = 0; j < 3; ++j) {
    Vector3<double> d = Vector3<double>::Zero();
    d(j) = h;
    J.col(j) = (f(d) - f(-d)) / (2 * h);
  }
  const Matrix3<double> design = closed_loop_matrix(v_r0, w_r, GainSchedule<double>{}.at(v_r0).K);
  EXPECT_LT((J - design).norm(), 1e-6);
}

TYPED_TEST(ControllerTest, NonFiniteInputGivesZeroCommand) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  ReferenceSample<S> ref;
  ref.x = S(0.1);
  ref.v_r0 = S(0.3);
  for (const auto& c : all_controllers<S>()) {
    std::vector<std::pair<Pose2<S>, ReferenceSample<S>>> cases;
    cases.push_back({Pose2<S>{nan, S(0), S(0)}, ref});
    cases.push_back({Pose2<S>{S(0), inf, S(0)}, ref});
    cases.push_back({Pose2<S>{S(0), S(0), nan}, ref});
    auto bad = ref;
    bad.v_r0 = nan;
    cases.push_back({Pose2<S>{}, bad});
    bad = ref;
    bad.omega_r = -inf;
    cases.push_back({Pose2<S>{}, bad});
    bad = ref;
    bad.psi = nan;
    cases.push_back({Pose2<S>{}, bad});
    for (const auto& [pose, r] : cases) {
      const auto out = c->compute(pose, r, S(0.1));
      EXPECT_TRUE(out.has(ControlFlag::invalid_input)) << c->name();
      EXPECT_FALSE(out.valid());
      EXPECT_EQ(out.command.v, S(0)) << c->name();
      EXPECT_EQ(out.command.omega, S(0)) << c->name();
      EXPECT_TRUE(out.error.allFinite());
      EXPECT_TRUE(std::isfinite(out.v_r) && std::isfinite(out.p));
    }
    const auto out = c->compute(Pose2<S>{}, ref, nan);  // non-finite theta_hat
    EXPECT_TRUE(out.has(ControlFlag::invalid_input)) << c->name();
    EXPECT_EQ(out.command.v, S(0));
  }
  // Mode off does not use theta_hat, so a NaN there is harmless.
  TiltCompensationConfig<S> off;
  off.mode = TiltCompensationMode::off;
  const LpvController<S> lpv(GainSchedule<S>{}, off);
  EXPECT_TRUE(lpv.compute(Pose2<S>{}, ref, nan).ok());
}

// A non-finite pose, reference or (tilt modes other than off) theta_hat value gives
// invalid_input, whichever input it is and whatever the other inputs: LpvController's good path
// finds it through the outputs it reaches (v, omega, v_r) and theta_hat, so it is tried in every
// slot, as NaN and both infinities, next to inputs with exact zeros (psi = 0: sin = 0, e = 0),
// for every controller, tilt mode and (LPV) schedule kind.
TYPED_TEST(ControllerTest, EveryNonFiniteInputIsCaughtInEveryMode) {
  using S = TypeParam;
  const S bad_values[] = {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(),
                          -std::numeric_limits<S>::infinity()};
  std::vector<std::pair<Pose2<S>, ReferenceSample<S>>> bases;
  ReferenceSample<S> ref;  // the robot on the reference: e = 0, psi = 0
  ref.v_r0 = S(0.3);
  bases.push_back({Pose2<S>{}, ref});
  ref.x = S(0.1), ref.y = S(-0.05), ref.psi = S(3.1), ref.omega_r = S(0.2);
  bases.push_back({Pose2<S>{S(0.02), S(0.01), S(-3.1)}, ref});  // e3 wraps
  ref.v_r0 = S(0);  // the stop sample: p clamped at p_min
  bases.push_back({Pose2<S>{S(1), S(2), S(1.5707964)}, ref});
  GainSchedule<S> slope;
  slope.slope_aware = true;
  slope.cos_theta_min = S(0.8);
  slope.K2 = paper_K1<S>();
  for (const TiltCompensationMode mode : {TiltCompensationMode::feedforward_only,
                                          TiltCompensationMode::whole_command,
                                          TiltCompensationMode::off}) {
    TiltCompensationConfig<S> tilt;
    tilt.mode = mode;
    auto controllers = all_controllers<S>(tilt);
    controllers.push_back(std::make_unique<LpvController<S>>(slope, tilt));
    for (const auto& c : controllers) {
      for (const auto& [pose0, ref0] : bases) {
        for (int slot = 0; slot < 9; ++slot) {
          for (const S bad : bad_values) {
            Pose2<S> pose = pose0;
            ReferenceSample<S> r = ref0;
            S theta = S(0.1);
            S* const in[] = {&pose.x, &pose.y, &pose.psi, &r.x, &r.y, &r.psi, &r.v_r0};
            *(slot < 7 ? in[slot] : slot == 7 ? &r.omega_r : &theta) = bad;
            const ControlResult<S> out = c->compute(pose, r, theta);
            const bool ignored = slot == 8 && mode == TiltCompensationMode::off;
            EXPECT_EQ(out.valid(), ignored)
                << c->name() << " mode " << int(mode) << " slot " << slot << " value " << bad;
            if (!ignored) {
              EXPECT_EQ(to_string(out.status), "invalid_input");
              EXPECT_EQ(out.command.v, S(0));
              EXPECT_EQ(out.command.omega, S(0));
              EXPECT_EQ(out.error, Vector3<S>::Zero());
            }
          }
        }
      }
    }
  }
}

// LpvController's good path (the paper's tilt mode and schedule) computes the step first and
// checks it once at the end; its bits are those of the parts the checked path strings together:
// eq. (6), eq. (11) with its clamp, the schedule with its clamp, eq. (8) with v scaled by 1.
TYPED_TEST(ControllerTest, LpvGoodPathIsBitIdenticalToItsParts) {
  using S = TypeParam;
  using std::cos;
  const LpvController<S> lpv;
  const GainSchedule<S> schedule;
  const TiltCompensationConfig<S> tilt;
  const ReferenceTrajectory<S> traj = sloped_reference<S>();
  int p_clamped = 0, tilt_clamped = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.01 * k;
    ReferenceSample<S> ref = traj.evaluate(S(std::fmod(t, double(traj.duration()))));
    ref.v_r0 *= S(1.0 + 0.8 * std::sin(0.37 * t));  // below p_min and above p_max too
    const Pose2<S> pose{ref.x - S(0.05 * std::cos(0.7 * t)), ref.y + S(0.04 * std::sin(0.9 * t)),
                        S(wrap_angle(double(ref.psi) + 0.3 * std::sin(1.3 * t)))};
    const S theta = S(1.2 * std::sin(0.11 * t));  // beyond max_tilt (60 deg) too
    const ControlResult<S> r = lpv.compute(pose, ref, theta);
    const Vector3<S> e = tracking_error(pose, ref);
    const TiltCompensation<S> tc = compensate_tilt(ref.v_r0, theta, tilt);
    const ScheduledGain<S> g = schedule.at(tc.v_r);
    const S v = S(1) * (tc.v_r * cos(e(2)) + g.K.row(0).dot(e));
    const S omega = ref.omega_r + g.K.row(1).dot(e);
    ASSERT_EQ(r.command.v, v) << "k = " << k;
    ASSERT_EQ(r.command.omega, omega) << "k = " << k;
    ASSERT_EQ(r.yaw_rate, omega) << "k = " << k;
    ASSERT_EQ(r.error, e) << "k = " << k;
    ASSERT_EQ(r.v_r, tc.v_r) << "k = " << k;
    ASSERT_EQ(r.p, g.p_used) << "k = " << k;
    ASSERT_EQ(r.has(ControlFlag::parameter_clamped), g.clamped) << "k = " << k;
    ASSERT_EQ(r.has(ControlFlag::tilt_clamped), tc.clamped) << "k = " << k;
    ASSERT_TRUE(r.valid()) << "k = " << k;
    p_clamped += g.clamped;
    tilt_clamped += tc.clamped;
  }
  EXPECT_GT(p_clamped, 100);  // the clamps were exercised
  EXPECT_GT(tilt_clamped, 100);
}

TYPED_TEST(ControllerTest, ClampFlags) {
  using S = TypeParam;
  const LpvController<S> lpv;
  ReferenceSample<S> ref;
  ref.v_r0 = S(0.45);
  // 0.45 / cos(0.5) = 0.51 > p_max: parameter clamped, command still finite.
  auto r = lpv.compute(Pose2<S>{}, ref, S(0.5));
  EXPECT_TRUE(r.has(ControlFlag::parameter_clamped));
  EXPECT_FALSE(r.has(ControlFlag::tilt_clamped));
  EXPECT_TRUE(r.valid());
  EXPECT_EQ(r.p, S(0.5));
  EXPECT_NEAR(r.v_r, S(0.45) / std::cos(S(0.5)), Tol<S>::loose);
  // theta_hat beyond max_tilt (60 deg).
  ref.v_r0 = S(0.2);
  r = lpv.compute(Pose2<S>{}, ref, S(1.3));
  EXPECT_TRUE(r.has(ControlFlag::tilt_clamped));
  EXPECT_NEAR(r.v_r, S(0.4), Tol<S>::loose);  // 0.2 / cos(60 deg)
  // The stop sample at the end of a reference (v_r0 = 0) is below p_min: clamped but valid.
  ref.v_r0 = S(0);
  r = lpv.compute(Pose2<S>{}, ref, S(0));
  EXPECT_TRUE(r.has(ControlFlag::parameter_clamped));
  EXPECT_NEAR(r.command.v, S(0), Tol<S>::tight);
  EXPECT_STREQ(lpv.name(), "lpv");
}

TEST(Controllers, ConstructorsValidate) {
  GainSchedule<double> g;
  g.p_min = 1.0;
  EXPECT_THROW(LpvController<double>{g}, std::invalid_argument);
  NonlinearControllerConfig<double> nc;
  nc.zeta = -1;
  try {
    NonlinearController<double> c(nc);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("zeta"), std::string::npos);
  }
  Matrix23<double> K = Matrix23<double>::Zero();
  K(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(LinearController<double>{K}, std::invalid_argument);
  TiltCompensationConfig<double> t;
  t.max_tilt = -1;
  EXPECT_THROW((LpvController<double>{GainSchedule<double>{}, t}), std::invalid_argument);
}

}  // namespace
}  // namespace lpv_tracker::test
