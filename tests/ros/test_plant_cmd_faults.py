#!/usr/bin/env python3
"""Bad cmd_vel into lpv_tracker_plant, in real time and without a controller: this test is the
only cmd_vel publisher. NaN / inf commands and a finite one whose wheel speeds overflow stop the
wheels with an ERROR log, a huge finite command is scaled down to the motors' speed limit
(curvature kept) without blowing the physics up, the odometry stays finite throughout, and a
good command afterwards moves the robot again; without any cmd_vel the wheels stop after
cmd_vel_timeout. The plant's cmd_vel diagnostic says so: ERROR while a bad command stands, WARN
while commands are scaled or from the timeout to the next command, OK again on good ones."""

import math
import sys
import threading
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
# paper_ramps: flat for x < 1 m; the commands below keep the robot on circles of 0.5 m radius
SCENARIO = str(Path(ARGS.source) / "config/scenarios/paper_ramps.yaml")
CMD_RATE = 50.0  # [Hz] of this test's cmd_vel publisher
GOOD = (0.3, 0.6)  # [m/s, rad/s]: a circle of 0.5 m radius
HUGE = (1e9, 2e9)  # [m/s, rad/s]: finite, curvature 2 1/m as GOOD's
OVERFLOW = (1e308, 0.0)  # [m/s]: finite, but v / wheel_radius overflows to inf
# default robot (config/robots/default.yaml): wheels.radius 0.075 m, track 0.34 m,
# max_speed 15 rad/s; HUGE saturated: outer wheel at 15 rad/s, inner at 15 * 0.66 / 1.34
WHEEL_R, TRACK, WHEEL_MAX = 0.075, 0.34, 15.0
_INNER = WHEEL_MAX * (1 - 2 * 0.17) / (1 + 2 * 0.17)
HUGE_V = WHEEL_R * (WHEEL_MAX + _INNER) / 2  # [m/s] 0.84
HUGE_W = WHEEL_R * (WHEEL_MAX - _INNER) / TRACK  # [rad/s] 1.68
LIMIT_RTOL = 0.05  # [-] measured speeds may exceed the saturated command by this much
REACH_RTOL = 0.15  # [-] ... and must reach it to within this (motor ramp 3 m/s^2, 1 s phase)
CURVATURE_RTOL = 0.10  # [-] omega / v of the saturated command vs HUGE's
STOP = 0.5  # [s] a bad command stops the robot within this (ramp 0.84 m/s / 3 m/s^2 + latency)
TIMEOUT = 0.5  # [s] the plant's default cmd_vel_timeout
STOPPED_SPEED = 0.03  # [m/s]
STOPPED_RATE = 0.05  # [rad/s]
MOVING_SPEED = 0.2  # [m/s] in the last MOVING_WINDOW of a good phase
MOVING_WINDOW = 0.3  # [s]
LOG_REACT = 0.5  # [s] allowed for an ERROR / WARN log to reach /rosout
PLANT = "/lpv_tracker_plant"
DIAGNOSTIC_PERIOD = 0.2  # [s] the plant's ~diagnostic_period here (realtime: wall time)
CMD_STATUS = "lpv_tracker_plant: cmd_vel"


class Recorder:
    """Publishes self.cmd at CMD_RATE; records odom (wall time, v, omega, all finite) and the
    plant's /rosout messages."""

    def __init__(self):
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Log

        self.lock = threading.Lock()
        self.cmd = None  # (v, omega) or None: publish nothing
        self.odom = []  # (wall time, forward speed [m/s], yaw rate [rad/s], every field finite)
        self.logs = []  # (wall time, level, text)
        self.diags = []  # (wall time, level, message) of the plant's cmd_vel status
        self.pub = rospy.Publisher("cmd_vel", Twist, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("odom", Odometry, self.on_odom, tcp_nodelay=True)
        rospy.Subscriber("/rosout", Log, self.on_log)
        rospy.Subscriber("diagnostics", DiagnosticArray, self.on_diag)
        self.running = True
        self.thread = threading.Thread(target=self.publish_loop, daemon=True)
        self.thread.start()

    def publish_loop(self):
        from geometry_msgs.msg import Twist

        while self.running:
            cmd = self.cmd
            if cmd is not None:
                t = Twist()
                t.linear.x, t.angular.z = cmd
                self.pub.publish(t)
            time.sleep(1.0 / CMD_RATE)

    def on_odom(self, m):
        p, q, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
        values = [p.x, p.y, p.z, q.x, q.y, q.z, q.w, tw.linear.x, tw.linear.y, tw.linear.z,
                  tw.angular.x, tw.angular.y, tw.angular.z]
        with self.lock:
            self.odom.append((time.time(), tw.linear.x, tw.angular.z,
                              all(math.isfinite(x) for x in values)))

    def on_log(self, m):
        if m.name == PLANT:
            with self.lock:
                self.logs.append((time.time(), m.level, m.msg))

    def on_diag(self, m):
        with self.lock:
            self.diags.extend((time.time(), s.level, s.message) for s in m.status
                              if s.name == CMD_STATUS)

    def window(self, series, t0, t1):
        with self.lock:
            return [x for x in series if t0 <= x[0] <= t1]


class PlantCmdFaults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospy

        devel = Path(ARGS.devel) / "lib/lpv_tracker"
        cls.plant = ros_harness.spawn(
            [str(devel / "lpv_tracker_plant"), f"_scenario:={SCENARIO}", "_mode:=realtime",
             "_duration:=60", f"_diagnostic_period:={DIAGNOSTIC_PERIOD}"], ENV,
            WORK / "plant.log")
        rospy.init_node("plant_cmd_faults", anonymous=True, disable_signals=True)
        cls.rec = Recorder()

    @classmethod
    def tearDownClass(cls):
        cls.rec.running = False
        ros_harness.stop(cls.plant)

    def phase(self, cmd, seconds):
        self.rec.cmd = cmd
        t0 = time.time()
        time.sleep(seconds)
        return t0, time.time()

    def assert_odom_finite(self, t0, t1, what):
        odom = self.rec.window(self.rec.odom, t0, t1)
        self.assertGreater(len(odom), 20, f"{what}: odometry stopped")
        self.assertTrue(all(ok for *_, ok in odom), f"{what}: non-finite odometry")
        self.assertIsNone(self.plant.poll(), f"{what}: the plant exited (see plant.log)")

    def assert_moving(self, t0, t1, what):
        self.assert_odom_finite(t0, t1, what)
        last = self.rec.window(self.rec.odom, t1 - MOVING_WINDOW, t1)
        self.assertTrue(last and all(v > MOVING_SPEED for _, v, _, _ in last),
                        f"{what}: not moving {[round(v, 3) for _, v, _, _ in last]}")

    def assert_stopped_with_error(self, t0, t1, what):
        """Stopped within STOP of t0 and until t1; an ERROR log about cmd_vel. Returns the time
        to stop [s]: from t0 to the first odometry after which every speed is below the
        thresholds."""
        self.assert_odom_finite(t0, t1, what)
        odom = self.rec.window(self.rec.odom, t0, t1)
        moving = [t for t, v, w, _ in odom
                  if abs(v) >= STOPPED_SPEED or abs(w) >= STOPPED_RATE]
        t_stop = (moving[-1] if moving else t0) - t0
        self.assertLess(t_stop, STOP, f"{what}: stopped only after {t_stop:.3f} s")
        self.assertLess(t_stop, t1 - t0 - 0.2, f"{what}: never stopped")
        logs = self.rec.window(self.rec.logs, t0, t1 + LOG_REACT)
        errors = [m for _, level, m in logs if level == 8]  # rosgraph_msgs/Log.ERROR
        self.assertTrue(any("cmd_vel" in m for m in errors), f"{what}: logs {logs}")
        self.assert_diagnostic(t0, t1, 2, "invalid cmd_vel", what)  # ERROR
        return t_stop

    def assert_diagnostic(self, t0, t1, level, needle, what):
        """The plant's cmd_vel status reached `level` with `needle` in [t0 + STOP, t1]."""
        diags = self.rec.window(self.rec.diags, t0 + STOP, t1)
        self.assertTrue(any(lv == level and needle in m for _, lv, m in diags),
                        f"{what}: cmd_vel diagnostics {diags}")

    def test_bad_commands_in_sequence(self):
        deadline = time.time() + 20
        while time.time() < deadline and (
                self.rec.pub.get_num_connections() == 0 or not self.rec.odom):
            time.sleep(0.05)
        self.assertTrue(self.rec.odom, "no odometry from the plant")
        t0, t1 = self.phase(GOOD, 1.2)
        self.assert_moving(t0, t1, "start")
        self.assert_diagnostic(t0, t1, 0, "commands applied", "start")  # OK

        stops = {}
        for name, bad in [("NaN v", (math.nan, GOOD[1])), ("inf omega", (GOOD[0], math.inf)),
                          ("-inf v, NaN omega", (-math.inf, math.nan)),
                          ("overflowing v", OVERFLOW)]:
            stops[name] = self.assert_stopped_with_error(*self.phase(bad, 1.0), name)
            t0, t1 = self.phase(GOOD, 1.0)
            self.assert_moving(t0, t1, f"after {name}")
            self.assert_diagnostic(t0, t1, 0, "commands applied", f"after {name}")

        # huge but finite: scaled down to the wheel speed limit, curvature kept, no blow-up
        t0, t1 = self.phase(HUGE, 1.2)
        self.assert_odom_finite(t0, t1, "huge command")
        odom = self.rec.window(self.rec.odom, t0, t1)
        v_max = max(v for _, v, _, _ in odom)
        w_max = max(abs(w) for _, _, w, _ in odom)
        self.assertLess(v_max, HUGE_V * (1 + LIMIT_RTOL), "speed beyond the motors' limit")
        self.assertLess(w_max, HUGE_W * (1 + LIMIT_RTOL), "yaw rate beyond the motors' limit")
        last = self.rec.window(self.rec.odom, t1 - MOVING_WINDOW, t1)
        self.assertTrue(last, "no odometry")
        for _, v, w, _ in last:
            self.assertGreater(v, HUGE_V * (1 - REACH_RTOL), "saturated command not applied")
            self.assertAlmostEqual(w / v, HUGE[1] / HUGE[0], delta=CURVATURE_RTOL * 2.0)
        logs = self.rec.window(self.rec.logs, t0, t1 + LOG_REACT)
        self.assertTrue(any(level == 4 and "limit" in m for _, level, m in logs),  # WARN
                        f"no saturation warning: {logs}")
        self.assert_diagnostic(t0, t1, 1, "wheel speed limit", "huge command")  # WARN
        stops["after huge"] = self.assert_stopped_with_error(
            *self.phase((math.nan, 0.0), 1.0), "NaN after huge")
        self.assert_moving(*self.phase(GOOD, 1.2), "after huge")
        # no cmd_vel at all: stopped after cmd_vel_timeout (0.5 s), WARN log and diagnostic
        t0, t1 = self.phase(None, 1.5)
        self.assert_odom_finite(t0, t1, "cmd_vel timeout")
        quiet = self.rec.window(self.rec.odom, t0 + TIMEOUT + STOP, t1)
        self.assertTrue(quiet and all(abs(v) < STOPPED_SPEED for _, v, _, _ in quiet),
                        f"cmd_vel timeout: still moving {[round(v, 3) for _, v, _, _ in quiet]}")
        logs = self.rec.window(self.rec.logs, t0, t1 + LOG_REACT)
        self.assertTrue(any(level == 4 and "no cmd_vel" in m for _, level, m in logs), logs)
        # WARN from the timeout (about t0 + TIMEOUT) until the next command: every report a
        # further STOP later says so, however the first one fell against the period
        late = self.rec.window(self.rec.diags, t0 + TIMEOUT + STOP, t1)
        self.assertTrue(late and all(lv == 1 and "cmd_vel timed out" in m for _, lv, m in late),
                        f"cmd_vel timeout: cmd_vel diagnostics {late}")
        self.assert_moving(*self.phase(GOOD, 1.2), "after the timeout")
        print("time to stop [s]: " + ", ".join(f"{k} {v:.3f}" for k, v in stops.items()) +
              f"; saturated v max {v_max:.3f} m/s (limit {HUGE_V:.3f}), "
              f"omega max {w_max:.3f} rad/s (limit {HUGE_W:.3f})")


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
