// FollowPathGoals (the FollowPath action's decisions without ROS) over a ControllerCore that
// drives a kinematic robot: goal -> feedback -> success, preemption within the command limits,
// cancel decelerating at them, aborts by the gate, bad goals rejected naming why, re-timing.
// End to end on a roscore: tests/ros/test_follow_path_action.py.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lpv_tracker/node/follow_path_goals.hpp"
#include "node_test_support.hpp"

namespace lt = lpv_tracker;
namespace ln = lpv_tracker::node;
using ln::test::at;
using ln::test::limits;
using ln::GoalCode;
using ln::GoalPhase;

namespace {

constexpr double kDt = 0.01;     // [s]
constexpr double kT0 = 100.0;    // [s] first stamp
constexpr double kVMax = 0.5;    // [m/s]
constexpr double kAMax = 1.0;    // [m/s^2]
constexpr double kWMax = 2.0;    // [rad/s]
constexpr double kWAcc = 4.0;    // [rad/s^2]
constexpr double kRtol = 1e-9;

ln::ControllerCoreConfig config() {
  ln::ControllerCoreConfig c;
  c.kalman.r = 1e-4;
  c.imu_timing.gap_timeout = 0.05;
  c.imu_timing.nominal_period = kDt;
  c.control_period = kDt;
  c.safety.limits.linear = limits(kVMax, kAMax);
  c.safety.limits.angular = limits(kWMax, kWAcc);
  return c;
}

/// A straight path from (x0, y0) along heading psi at `speed` for `duration`, poses 0.1 s
/// apart, times from `t0`.
std::vector<ln::TimedPose> line(double x0, double y0, double psi, double speed, double duration,
                                double t0 = 0.0) {
  std::vector<ln::TimedPose> p;
  for (int k = 0; k * 0.1 <= duration + 1e-9; ++k) {
    const double d = speed * 0.1 * k;
    p.push_back({t0 + 0.1 * k, x0 + d * std::cos(psi), y0 + d * std::sin(psi), psi});
  }
  return p;
}

/// A kinematic robot under the core (IMU, odometry, timer tick per step, clock = stamp) with
/// the goals' supervisor after every step, as lpv_tracker_controller runs them.
class Loop {
 public:
  explicit Loop(ln::ControllerCoreConfig c = config(), double feedback_period = 0.0)
      : core(std::move(c)), goals(core, feedback_period) {}

  void step() {
    ln::StampedImu m;
    m.stamp = at(t);
    m.sample.specific_force << 0.0, 0.0, 9.81;
    core.on_imu(m, at(t));
    ln::OdometrySample o;
    o.stamp = at(t);
    o.pose = {x + offset_x, y, psi};
    core.on_odometry(o, at(t));
    const ln::Reaction r = core.on_timer(at(t));
    ASSERT_NE(r.step, nullptr);
    last = *r.step;
    events = goals.on_step(last);
    if (events.feedback) feedback.push_back(*events.feedback);
    if (events.finished) results.push_back(*events.finished);
    v.push_back(last.cmd.v);
    w.push_back(last.cmd.omega);
    if (last.publish_cmd) cmd = last.cmd;
    x += cmd.v * std::cos(psi) * kDt;
    y += cmd.v * std::sin(psi) * kDt;
    psi += cmd.omega * kDt;
    t += kDt;
  }
  void run(double seconds) {
    for (int k = 0; k < int(std::lround(seconds / kDt)); ++k) step();
  }
  ln::FollowPathGoals::Submission submit(std::uint64_t id, std::vector<ln::TimedPose> poses,
                                         const ln::FollowPathOptions& o = {}) {
    return goals.submit(id, std::move(poses), o, at(t));
  }

  ln::ControllerCore core;
  ln::FollowPathGoals goals;
  ln::ControlStep last{};
  ln::FollowPathGoals::StepEvents events;
  std::vector<ln::GoalFeedbackData> feedback;
  std::vector<ln::GoalResultData> results;
  std::vector<double> v, w;  ///< every step's command
  lt::Command<double> cmd{};
  double t = kT0, x = 0, y = 0, psi = 0, offset_x = 0;
};

/// Every step's |v|, |omega| within the velocity limits and their changes within the
/// acceleration limits (from rest).
void expect_within_limits(const Loop& f) {
  for (std::size_t k = 0; k < f.v.size(); ++k) {
    const double v0 = k == 0 ? 0.0 : f.v[k - 1], w0 = k == 0 ? 0.0 : f.w[k - 1];
    EXPECT_LE(std::abs(f.v[k]), kVMax * (1 + kRtol)) << k;
    EXPECT_LE(std::abs(f.w[k]), kWMax * (1 + kRtol)) << k;
    EXPECT_LE(std::abs(f.v[k] - v0), kAMax * kDt * (1 + kRtol)) << k;
    EXPECT_LE(std::abs(f.w[k] - w0), kWAcc * kDt * (1 + kRtol)) << k;
  }
}

bool has(const std::string& s, const char* needle) { return s.find(needle) != std::string::npos; }

}  // namespace

TEST(FollowPathGoals, GoalGivesFeedbackAndSucceedsStoppedAtTheEnd) {
  Loop f;
  f.run(0.2);  // inputs fresh, no reference yet: zero
  EXPECT_EQ(f.v.back(), 0.0);
  // 1.5 m at 0.3 m/s; the stamps are relative (an absolute origin 1000 s is ignored)
  const auto s = f.submit(7, line(0, 0, 0, 0.3, 5.0, 1000.0));
  ASSERT_TRUE(s.accepted) << s.rejection.message;
  EXPECT_FALSE(s.preempted);
  EXPECT_EQ(f.goals.phase(), GoalPhase::active);
  // starts at the newest odometry (one step before the clock here)
  EXPECT_NEAR(s.path->start_time(), f.core.seconds(at(f.t - kDt)), 1e-9);
  EXPECT_NEAR(s.path->length(), 1.5, 1e-12);
  f.run(7.0);
  ASSERT_EQ(f.results.size(), 1u);
  EXPECT_EQ(f.results[0].id, 7u);
  EXPECT_EQ(f.results[0].code, GoalCode::succeeded);
  EXPECT_TRUE(has(f.results[0].message, "stopped 0.0")) << f.results[0].message;
  EXPECT_TRUE(has(f.results[0].message, "m from its end pose")) << f.results[0].message;
  EXPECT_EQ(f.goals.phase(), GoalPhase::idle);
  EXPECT_NEAR(f.x, 1.5, 0.05);
  EXPECT_NEAR(f.y, 0.0, 1e-9);
  // feedback every step (period 0): progress monotonic, errors small, the limits in force
  ASSERT_GT(f.feedback.size(), 500u);
  for (std::size_t k = 1; k < f.feedback.size(); ++k) {
    EXPECT_GE(f.feedback[k].s, f.feedback[k - 1].s) << k;
    EXPECT_GE(f.feedback[k].time, f.feedback[k - 1].time) << k;
  }
  const ln::GoalFeedbackData& mid = f.feedback[250];  // 2.5 s in
  EXPECT_NEAR(mid.fraction, 0.5, 0.01);
  EXPECT_NEAR(mid.time, 2.51, 1e-9);  // the first step is kDt after the path's start
  EXPECT_DOUBLE_EQ(mid.duration, 5.0);
  EXPECT_DOUBLE_EQ(mid.length, 1.5);
  EXPECT_LT(std::hypot(mid.e1, mid.e2), 0.05);
  EXPECT_NEAR(mid.v, 0.3, 0.02);
  EXPECT_DOUBLE_EQ(mid.max_velocity, kVMax);
  EXPECT_DOUBLE_EQ(mid.max_acceleration, kAMax);
  EXPECT_DOUBLE_EQ(mid.max_angular_velocity, kWMax);
  EXPECT_DOUBLE_EQ(mid.max_angular_acceleration, kWAcc);
  EXPECT_DOUBLE_EQ(f.feedback.back().fraction, 1.0);
  expect_within_limits(f);
}

TEST(FollowPathGoals, APathStartsAtTheNewestOdometryOrTheClockWhenThatIsStale) {
  Loop f;
  f.run(0.5);  // odometry up to t - kDt
  EXPECT_NEAR(f.core.path_start_time(at(f.t)), f.core.seconds(at(f.t - kDt)), 1e-9);
  EXPECT_NEAR(f.core.path_start_time(at(f.t + 1.0)), f.core.seconds(at(f.t + 1.0)), 1e-9);
  ln::ControllerCore fresh(config());  // no odometry yet: the clock
  EXPECT_DOUBLE_EQ(fresh.path_start_time(at(5.0)), 0.0);
  ln::ControllerCoreConfig lockstep = config();  // the odometry's, whatever the clock says
  lockstep.trigger = ln::Trigger::odom;
  lockstep.sync_imu = true;
  ln::ControllerCore sync(lockstep);
  ln::OdometrySample o;
  o.stamp = at(10.0);
  sync.on_odometry(o, at(10.0));
  EXPECT_DOUBLE_EQ(sync.path_start_time(at(10.5)), 0.0);
  EXPECT_DOUBLE_EQ(sync.path_start_time(at(9.0)), 0.0);
}

TEST(FollowPathGoals, FeedbackComesEveryFeedbackPeriod) {
  Loop f(config(), 0.1);
  ASSERT_TRUE(f.submit(1, line(0, 0, 0, 0.3, 5.0)).accepted);
  f.run(1.0);
  EXPECT_EQ(f.feedback.size(), 10u);  // 100 steps, one feedback per 0.1 s of stamp time
  EXPECT_THROW(ln::FollowPathGoals(f.core, -1.0), std::invalid_argument);
  EXPECT_THROW(ln::FollowPathGoals(f.core, NAN), std::invalid_argument);
}

TEST(FollowPathGoals, ANewGoalPreemptsWithinTheCommandLimits) {
  Loop f;
  ASSERT_TRUE(f.submit(1, line(0, 0, 0, 0.2, 10.0)).accepted);
  f.run(2.0);
  ASSERT_NEAR(f.v.back(), 0.2, 0.02);
  // a faster path from where the robot is, turning away: the command changes at the limits
  const auto s = f.submit(2, line(f.x, f.y, 0.8, 0.35, 10.0));
  ASSERT_TRUE(s.accepted) << s.rejection.message;
  ASSERT_TRUE(s.preempted);
  EXPECT_EQ(s.preempted->id, 1u);
  EXPECT_EQ(s.preempted->code, GoalCode::preempted);
  EXPECT_TRUE(has(s.preempted->message, "preempted")) << s.preempted->message;
  EXPECT_EQ(f.goals.current(), 2u);
  const std::size_t at_preempt = f.v.size();
  f.run(8.0);  // converged well before the path's end (10 s)
  expect_within_limits(f);
  // the heading error of 0.8 rad is taken out by a turn that hits the angular limits
  double w_peak = 0;
  for (std::size_t k = at_preempt; k < f.w.size(); ++k) w_peak = std::max(w_peak, f.w[k]);
  EXPECT_GT(w_peak, 0.5);
  EXPECT_TRUE(f.results.empty());  // goal 2 still running
  EXPECT_NEAR(f.v.back(), 0.35, 0.02);
  EXPECT_NEAR(f.psi, 0.8, 0.05);
}

TEST(FollowPathGoals, CancelDeceleratesAtTheLimitAndReportsOnceStopped) {
  Loop f;
  ASSERT_TRUE(f.submit(3, line(0, 0, 0, 0.4, 10.0)).accepted);
  f.run(3.0);
  const double v0 = f.v.back();
  ASSERT_NEAR(v0, 0.4, 0.02);
  EXPECT_FALSE(f.goals.cancel(99));  // not the current goal
  EXPECT_EQ(f.goals.phase(), GoalPhase::active);
  ASSERT_TRUE(f.goals.cancel(3));
  EXPECT_EQ(f.goals.phase(), GoalPhase::canceling);
  int steps = 0;
  while (f.results.empty() && steps < 200) {
    f.step();
    ++steps;
    EXPECT_TRUE(f.last.halted);
    if (f.results.empty()) {
      EXPECT_GT(f.last.cmd.v, 0.0) << steps;
    }
  }
  ASSERT_EQ(f.results.size(), 1u);
  EXPECT_EQ(f.results[0].code, GoalCode::canceled);
  EXPECT_EQ(f.results[0].id, 3u);
  EXPECT_EQ(f.last.cmd.v, 0.0);
  EXPECT_EQ(f.last.cmd.omega, 0.0);
  // at the deceleration limit: v0 / a_max of braking (one step of rounding)
  EXPECT_NEAR(steps * kDt, v0 / kAMax, kDt + 1e-9);
  expect_within_limits(f);
  f.run(1.0);  // stays stopped, no more results
  EXPECT_EQ(f.v.back(), 0.0);
  EXPECT_EQ(f.results.size(), 1u);
  EXPECT_FALSE(f.goals.cancel(3));
  // a new goal starts again from rest
  ASSERT_TRUE(f.submit(4, line(f.x, f.y, 0, 0.3, 5.0)).accepted);
  f.run(1.0);
  EXPECT_FALSE(f.last.halted);
  EXPECT_GT(f.v.back(), 0.2);
}

TEST(FollowPathGoals, BadGoalsAreRejectedNamingWhyAndTheCurrentGoalContinues) {
  Loop f;
  ASSERT_TRUE(f.submit(1, line(0, 0, 0, 0.3, 10.0)).accepted);
  f.run(1.0);
  auto nan_pose = line(0, 0, 0, 0.3, 1.0);
  nan_pose[3].y = NAN;
  auto back = line(0, 0, 0, 0.3, 1.0);
  back[2].t = back[1].t;
  ln::FollowPathOptions bad_scale, bad_speed, bad_end, nan_scale, big_scale;
  bad_scale.speed_scale = -1;
  nan_scale.speed_scale = NAN;
  big_scale.speed_scale = 11;
  bad_speed.max_speed = -0.1;
  bad_end.on_reference_end = "fly";
  struct Case {
    std::vector<ln::TimedPose> poses;
    ln::FollowPathOptions options;
    GoalCode code;
    const char* needle;
  };
  const std::vector<Case> cases = {
      {{}, {}, GoalCode::invalid_path, "path: empty"},
      {{{0, 0, 0, 0}}, {}, GoalCode::invalid_path, "at least two poses"},
      {nan_pose, {}, GoalCode::invalid_path, "poses[3]: non-finite"},
      {back, {}, GoalCode::invalid_path, "poses[2]: stamp does not increase"},
      {line(0, 0, 0, 0.3, 1.0), bad_scale, GoalCode::invalid_options, "speed_scale"},
      {line(0, 0, 0, 0.3, 1.0), nan_scale, GoalCode::invalid_options, "speed_scale"},
      {line(0, 0, 0, 0.3, 1.0), big_scale, GoalCode::invalid_options, "speed_scale"},
      {line(0, 0, 0, 0.3, 1.0), bad_speed, GoalCode::invalid_options, "max_speed"},
      {line(0, 0, 0, 0.3, 1.0), bad_end, GoalCode::invalid_options, "on_reference_end: 'fly'"},
  };
  std::uint64_t id = 10;
  for (const Case& c : cases) {
    const auto s = f.submit(++id, c.poses, c.options);
    EXPECT_FALSE(s.accepted) << c.needle;
    EXPECT_EQ(s.rejection.id, id);
    EXPECT_EQ(s.rejection.code, c.code) << c.needle;
    EXPECT_TRUE(has(s.rejection.message, c.needle)) << s.rejection.message;
    EXPECT_TRUE(has(s.rejection.message, "rejected: ")) << s.rejection.message;
    EXPECT_FALSE(s.preempted);
    EXPECT_EQ(f.goals.phase(), GoalPhase::active);
    EXPECT_EQ(f.goals.current(), 1u);
  }
  const auto r = ln::FollowPathGoals::reject(5, GoalCode::invalid_path, "no transform");
  EXPECT_EQ(r.message, "rejected: no transform");
  f.run(1.0);  // goal 1 still followed
  EXPECT_NEAR(f.v.back(), 0.3, 0.02);
  EXPECT_TRUE(f.results.empty());
  EXPECT_EQ(f.core.steps(), 200u);
}

TEST(FollowPathGoals, AnUntimedGoalIsTimeParameterisedByTheCoreAndSucceeds) {
  Loop f;
  // a planner's path: every stamp unset (NaN), an L of 1 m + 0.6 m
  std::vector<ln::TimedPose> p;
  for (int k = 0; k <= 10; ++k) p.push_back({NAN, 0.1 * k, 0.0, 0.0});
  for (int k = 1; k <= 6; ++k) p.push_back({NAN, 1.0, 0.1 * k, 0.0});
  const auto s = f.submit(1, p);
  ASSERT_TRUE(s.accepted) << s.rejection.message;
  EXPECT_FALSE(s.path->timed());
  EXPECT_NEAR(s.path->start_time(), f.core.path_start_time(at(f.t)), 1e-9);
  const double duration = s.path->end_time() - s.path->start_time();
  EXPECT_GT(duration, 1.6 / f.core.config().path_timing.max_velocity);  // rest to rest
  f.run(duration + 2.0);
  ASSERT_EQ(f.results.size(), 1u);
  EXPECT_EQ(f.results[0].code, GoalCode::succeeded) << f.results[0].message;
  EXPECT_NEAR(f.x, 1.0, 0.05);
  EXPECT_NEAR(f.y, 0.6, 0.05);
  EXPECT_NEAR(f.feedback.back().length, s.path->length(), 1e-12);
  expect_within_limits(f);
  // speed_scale < 1 and max_speed slow it down: a longer profile
  ln::FollowPathOptions slow;
  slow.speed_scale = 0.5;
  const auto s2 = f.submit(2, p, slow);
  ASSERT_TRUE(s2.accepted) << s2.rejection.message;
  EXPECT_GT(s2.path->end_time() - s2.path->start_time(), 1.5 * duration);
  EXPECT_DOUBLE_EQ(s2.path->timing()->config().max_velocity *
                       s2.path->timing()->config().speed_factor,
                   0.5 * f.core.config().path_timing.max_velocity);
  ln::FollowPathOptions capped;
  capped.max_speed = 0.1;
  const auto s3 = f.submit(3, p, capped);
  ASSERT_TRUE(s3.accepted) << s3.rejection.message;
  EXPECT_DOUBLE_EQ(s3.path->timing()->config().max_velocity, 0.1);
  // all stamps alike (navfn) is untimed too; some set and some not is refused naming the pose
  for (auto& q : p) q.t = 0.0;
  EXPECT_TRUE(f.submit(4, p).accepted);
  p[3].t = NAN;
  const auto bad = f.submit(5, p);
  EXPECT_FALSE(bad.accepted);
  EXPECT_EQ(bad.rejection.code, GoalCode::invalid_path);
  EXPECT_TRUE(has(bad.rejection.message, "poses[3]")) << bad.rejection.message;
  EXPECT_EQ(f.goals.current(), 4u);
}

TEST(FollowPathGoals, RetimingKnownAnswers) {
  const auto p = line(0, 0, 0, 0.4, 1.0, 50.0);  // 11 poses, 0.04 m per 0.1 s
  double k = 0;
  ln::FollowPathOptions o;
  auto r = ln::FollowPathGoals::retime(p, o, 3.0, &k);
  EXPECT_DOUBLE_EQ(k, 1.0);
  EXPECT_DOUBLE_EQ(r.front().t, 3.0);
  EXPECT_NEAR(r.back().t, 4.0, 1e-12);
  o.speed_scale = 2.0;  // twice as fast: half the time
  r = ln::FollowPathGoals::retime(p, o, 3.0, &k);
  EXPECT_DOUBLE_EQ(k, 2.0);
  EXPECT_NEAR(r.back().t, 3.5, 1e-12);
  o.max_speed = 0.5;  // 0.8 m/s at scale 2 slowed to 0.5 m/s
  r = ln::FollowPathGoals::retime(p, o, 0.0, &k);
  EXPECT_NEAR(k, 1.25, 1e-12);
  EXPECT_NEAR(r.back().t, 0.8, 1e-12);
  for (std::size_t i = 1; i < r.size(); ++i)
    EXPECT_LE((r[i].x - r[i - 1].x) / (r[i].t - r[i - 1].t), 0.5 * (1 + 1e-12)) << i;
  o.speed_scale = 0.0;
  o.max_speed = 1.0;  // slower than the bound already: unchanged
  r = ln::FollowPathGoals::retime(p, o, 0.0, &k);
  EXPECT_DOUBLE_EQ(k, 1.0);
  EXPECT_EQ(r.size(), p.size());
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_DOUBLE_EQ(r[i].x, p[i].x);
}

TEST(FollowPathGoals, SpeedScaleOptionDrivesFaster) {
  Loop f;
  ln::FollowPathOptions o;
  o.speed_scale = 1.25;  // a 0.3 m/s path at 0.375 m/s
  const auto s = f.submit(1, line(0, 0, 0, 0.3, 8.0), o);
  ASSERT_TRUE(s.accepted);
  EXPECT_NEAR(s.path->end_time() - s.path->start_time(), 8.0 / 1.25, 1e-9);
  f.run(3.0);
  EXPECT_NEAR(f.v.back(), 0.375, 0.02);
  EXPECT_DOUBLE_EQ(f.feedback.back().time_scale, 1.25);
}

TEST(FollowPathGoals, HoldOptionSucceedsAtTheEndAndKeepsControlling) {
  Loop f;  // the node's rule is stop
  ln::FollowPathOptions o;
  o.on_reference_end = "hold";
  ASSERT_TRUE(f.submit(1, line(0, 0, 0, 0.3, 2.0), o).accepted);
  EXPECT_EQ(f.core.reference_end(), ln::ReferenceEnd::hold);
  f.run(2.5);
  ASSERT_EQ(f.results.size(), 1u);
  EXPECT_EQ(f.results[0].code, GoalCode::succeeded);
  EXPECT_TRUE(has(f.results[0].message, "holding it")) << f.results[0].message;
  f.run(1.0);
  EXPECT_TRUE(f.last.publish_cmd);
  EXPECT_FALSE(f.last.status.reference_end_stop);
  EXPECT_NEAR(f.x, 0.6, 0.02);
  // the next goal without the option gets the node's rule again
  ASSERT_TRUE(f.submit(2, line(f.x, 0, 0, 0.3, 1.0)).accepted);
  EXPECT_EQ(f.core.reference_end(), ln::ReferenceEnd::stop);
}

TEST(FollowPathGoals, PoseJumpAbortsAndStopsAtTheLimits) {
  Loop f;
  ASSERT_TRUE(f.submit(1, line(0, 0, 0, 0.45, 10.0)).accepted);
  f.run(2.0);
  f.offset_x = 20.0;
  f.run(1.0);
  ASSERT_EQ(f.results.size(), 1u);
  EXPECT_EQ(f.results[0].code, GoalCode::pose_jump);
  EXPECT_TRUE(has(f.results[0].message, "pose jump")) << f.results[0].message;
  EXPECT_EQ(f.v.back(), 0.0);
  expect_within_limits(f);
}

TEST(FollowPathGoals, UnreachablePathAborts) {
  ln::ControllerCoreConfig c = config();
  c.safety.max_tracking_error = 1.0;
  Loop f(c);
  ASSERT_TRUE(f.submit(1, line(5, 0, 0, 0.3, 10.0)).accepted);  // 5 m ahead
  f.run(0.1);
  ASSERT_EQ(f.results.size(), 1u);
  EXPECT_EQ(f.results[0].code, GoalCode::tracking_error);
  EXPECT_TRUE(has(f.results[0].message, "max_tracking_error")) << f.results[0].message;
  f.run(1.0);
  EXPECT_EQ(f.v.back(), 0.0);
  EXPECT_TRUE(f.last.halted);
}

TEST(FollowPathGoals, ATopicPathReplacesTheGoal) {
  Loop f;
  EXPECT_FALSE(f.goals.on_topic_path());  // no goal: nothing to report
  ASSERT_TRUE(f.submit(1, line(0, 0, 0, 0.3, 10.0)).accepted);
  const auto r = f.goals.on_topic_path();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->code, GoalCode::replaced);
  EXPECT_EQ(f.goals.phase(), GoalPhase::idle);
}

TEST(FollowPathGoals, AGoalReplacesTheScenarioReference) {
  ln::ControllerCoreConfig c = config();
  lt::ReferenceTrajectoryConfig<double> ref;
  ref.segments = {lt::Segment<double>::line(100.0, 0.3)};
  c.reference = ref;  // along +x
  Loop f(c);
  f.run(1.0);
  ASSERT_NE(f.core.reference(), nullptr);
  ASSERT_TRUE(f.submit(1, line(f.x, f.y, 0.0, -0.2, 5.0)).accepted);  // backwards instead
  EXPECT_EQ(f.core.reference(), nullptr);
  f.run(2.0);
  EXPECT_LT(f.v.back(), -0.15);
  expect_within_limits(f);
}
