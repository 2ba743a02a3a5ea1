#!/usr/bin/env python3
"""The controller node on a real robot's terms (command limits, plausibility gate, end of the
reference, time), against the ODE plant node.

Lockstep (deterministic, recorded by the plant's ~bag, lossless): a relay in this test passes
the plant's odometry to the controller, adding 50 m to x from t = 3 s (a pose jump) or 5 m to
y throughout (a path 5 m away). At every recorded step |v| <= max_velocity and
|dv/dt| <= max_acceleration, omega likewise; the run ends in a stop (zero cmd_vel) with a named
ERROR in the control diagnostic and the flag in tracking_status; the plant got one cmd_vel per
step to the end (lockstep is never quiet).

Real time (trigger timer, as controller.launch): odometry and IMU through a relay that stamps
the first odometry 0, then the odometry and then the IMU 2^31 s ahead (each until the inputs
diagnostic names it: a handshake, as a single such message may fall between two timer steps and
never be seen stale), then one odometry 5 s back: the node keeps running, names each in the
inputs diagnostic, commands zero (or keeps tracking the newest pose for the old one) and tracks
again; after the end of the reference it publishes a stop, then no cmd_vel at all, and its
control diagnostic is OK."""

import math
import sys
import threading
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = str(Path(ARGS.source) / "config/scenarios/short_test.yaml")  # reference ~11 s
# [s] of plant time: the jump run goes past the reference's end (10.82 s) with
# on_reference_end stop (never quiet in lockstep); the far run ends before it
DURATION = {"jump": 11.5, "far": 8.0}
CONTROL_DT = 0.01  # [s]
V_MAX, V_MIN, A_MAX = 0.6, -0.3, 1.0  # [m/s, m/s, m/s^2] linear/x
W_MAX, W_ACC = 2.0, 4.0  # [rad/s, rad/s^2] angular/z
RTOL = 1e-9  # rounding of the limits in the recorded float64 values
JUMP_AT = 3.0  # [s] of plant time: the odometry jumps 50 m
LIMITS = [
    "_linear/x/has_velocity_limits:=true", f"_linear/x/max_velocity:={V_MAX}",
    f"_linear/x/min_velocity:={V_MIN}", "_linear/x/has_acceleration_limits:=true",
    f"_linear/x/max_acceleration:={A_MAX}", "_angular/z/has_velocity_limits:=true",
    f"_angular/z/max_velocity:={W_MAX}", "_angular/z/has_acceleration_limits:=true",
    f"_angular/z/max_acceleration:={W_ACC}", "_max_tracking_error:=1.0",
]
# real time
REACT = 0.3  # [s] for a fault to show in cmd_vel / diagnostics (relay + timer + load)
PHASE = 1.0  # [s]
END_STOP = 0.3  # [s] ~end_stop_duration
REAL_DURATION = 20.0  # [s] of plant time: the reference ends ~11 s after it starts
BIG = 2 ** 31 + 5  # [s]


def controller_cmd(extra):
    devel = Path(ARGS.devel) / "lib/lpv_tracker"
    return [str(devel / "lpv_tracker_controller"), f"_scenario:={SCENARIO}"] + LIMITS + extra


class OdomRelay:
    """odom -> relay/odom with an offset: `jump` adds 50 m to x from JUMP_AT, `far` 5 m to y."""

    def __init__(self, mode):
        import rospy
        from nav_msgs.msg import Odometry

        self.mode = mode
        self.pub = rospy.Publisher("relay/odom", Odometry, queue_size=10000, tcp_nodelay=True)
        self.sub = rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=10000,
                                    tcp_nodelay=True)

    def on_odom(self, m):
        t = m.header.stamp.to_sec() - 1.0  # plant time (~start_time 1 s)
        if self.mode == "jump" and t >= JUMP_AT - 1e-9:
            m.pose.pose.position.x += 50.0
        if self.mode == "far":
            m.pose.pose.position.y += 5.0
        self.pub.publish(m)

    def close(self):
        self.sub.unregister()
        self.pub.unregister()


def lockstep_run(mode):
    """A recorded lockstep run with the relay in `mode`: (plant exit code, bag path, log)."""
    import rospy

    bag = WORK / f"{mode}.bag"
    if bag.exists():
        bag.unlink()
    rospy.set_param("/use_sim_time", True)
    relay = OdomRelay(mode)
    devel = Path(ARGS.devel) / "lib/lpv_tracker"
    ctl = ros_harness.spawn(
        controller_cmd(["_trigger:=odom", "_sync_imu:=true", "_initial_pitch_source:=odom",
                        "_queue_size:=10000", "_on_reference_end:=stop",
                        "odom:=relay/odom", f"__name:=controller_{mode}"]),
        ENV, WORK / f"controller_{mode}.log")
    # the controller on relay/odom before the first state (lockstep would wait for an answer
    # to a state the relay could not pass on)
    deadline = time.time() + 30
    while relay.pub.get_num_connections() == 0 and time.time() < deadline:
        time.sleep(0.05)
    plant = ros_harness.spawn(
        [str(devel / "lpv_tracker_plant"), f"_scenario:={SCENARIO}", "_mode:=lockstep",
         f"_bag:={bag}", "_end_delay:=0.2", f"_duration:={DURATION[mode]}",
         f"__name:=plant_{mode}"],
        ENV, WORK / f"plant_{mode}.log")
    try:
        rc = plant.wait(timeout=90)
    except Exception:
        rc = None
    alive = ctl.poll() is None
    ros_harness.stop(plant)
    ros_harness.stop(ctl)
    relay.close()
    rospy.set_param("/use_sim_time", False)
    log = (WORK / f"plant_{mode}.log").read_text() + (WORK / f"controller_{mode}.log").read_text()
    return rc, alive, bag, log


def read_bag(bag):
    import rosbag

    status, cmds, diags = [], [], []
    with rosbag.Bag(str(bag)) as b:
        for topic, msg, _ in b.read_messages():
            if topic == "/tracking_status":
                status.append(msg)
            elif topic == "/cmd_vel":
                cmds.append(msg)
            elif topic == "/diagnostics":
                diags.append(msg)
    return status, cmds, diags


class Lockstep(unittest.TestCase):
    def check_run(self, mode, flag, needle):
        rc, alive, bag, log = lockstep_run(mode)
        self.assertEqual(rc, 0, log[-3000:])
        self.assertTrue(alive, "the controller exited: " + log[-2000:])
        status, cmds, diags = read_bag(bag)
        steps = round(DURATION[mode] / CONTROL_DT)
        self.assertEqual(len(status), steps)
        self.assertEqual(len(cmds), steps)  # one answer per step, also after the end
        v_prev = w_prev = 0.0
        t_prev = None
        worst_a = 0.0
        for s in status:
            v, w, t = s.v_cmd, s.omega_cmd, s.header.stamp.to_sec()
            self.assertTrue(math.isfinite(v) and math.isfinite(w))
            self.assertLessEqual(v, V_MAX * (1 + RTOL), f"t {t}")
            self.assertGreaterEqual(v, V_MIN * (1 + RTOL), f"t {t}")
            self.assertLessEqual(abs(w), W_MAX * (1 + RTOL), f"t {t}")
            if t_prev is not None:
                dt = t - t_prev
                self.assertGreater(dt, 0.0)
                a = abs(v - v_prev) / dt
                worst_a = max(worst_a, a)
                self.assertLessEqual(a, A_MAX * (1 + 1e-6), f"t {t}: dv/dt {a}")
                self.assertLessEqual(abs(w - w_prev) / dt, W_ACC * (1 + 1e-6), f"t {t}")
            v_prev, w_prev, t_prev = v, w, t
        for c, s in zip(cmds, status):  # what cmd_vel carried is what the status says
            self.assertEqual((c.linear.x, c.angular.z), (s.v_cmd, s.omega_cmd))
        last = status[-1]
        self.assertEqual((last.v_cmd, last.omega_cmd), (0.0, 0.0))
        self.assertTrue(getattr(last, flag), f"{flag} not set at the end")
        control = [st for d in diags for st in d.status if st.name.endswith("control")]
        self.assertEqual(control[-1].level, 2, control[-1].message)
        self.assertIn(needle, control[-1].message)
        print(f"{mode}: max |v| {max(abs(s.v_cmd) for s in status):.3f} m/s "
              f"(limit {V_MAX}), max |dv/dt| {worst_a:.3f} m/s^2 (limit {A_MAX}); "
              f"'{control[-1].message}'")
        return status

    def test_01_pose_jump(self):
        status = self.check_run("jump", "pose_jump", "pose jump")
        before = [s for s in status if s.header.stamp.to_sec() - 1.0 < JUMP_AT - 0.05]
        self.assertTrue(any(s.v_cmd > 0.2 for s in before), "never tracked before the jump")
        self.assertFalse(any(s.pose_jump for s in before))
        # past the reference's end in lockstep: still one cmd_vel per step (checked above)
        self.assertTrue(status[-1].reference_end_stop and status[-1].cmd_published)

    def test_02_path_5_m_away(self):
        status = self.check_run("far", "tracking_error_exceeded", "max_tracking_error")
        self.assertTrue(all(s.tracking_error_exceeded for s in status))


class Relay:
    """Real time: odom -> relay/odom, imu/data_raw -> relay/imu, passing or with one stamp
    fault (set `fault`: zero, odom_far, imu_far, odom_back); records cmd_vel, diagnostics and
    tracking_status with wall times."""

    def __init__(self):
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist
        from lpv_tracker.msg import TrackingStatus
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu

        self.lock = threading.Lock()
        self.fault = "zero"  # the first odometry messages the controller sees are stamped 0
        self.cmds, self.diags, self.status = [], [], []
        self.pub_odom = rospy.Publisher("relay/odom", Odometry, queue_size=10, tcp_nodelay=True)
        self.pub_imu = rospy.Publisher("relay/imu", Imu, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("odom", Odometry, self.on_odom, tcp_nodelay=True)
        rospy.Subscriber("imu/data_raw", Imu, self.on_imu, tcp_nodelay=True)
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd, tcp_nodelay=True)
        rospy.Subscriber("diagnostics", DiagnosticArray, self.on_diag)
        rospy.Subscriber("tracking_status", TrackingStatus, self.on_status)

    def on_odom(self, m):
        import rospy

        fault = self.fault
        if fault == "zero":
            m.header.stamp = rospy.Time(0)
        elif fault == "odom_far":  # until the test has seen the diagnostic and clears it
            m.header.stamp += rospy.Duration(BIG)
        elif fault == "odom_back":
            m.header.stamp -= rospy.Duration(5.0)
            self.fault = "pass"
        self.pub_odom.publish(m)

    def on_imu(self, m):
        import rospy

        if self.fault == "imu_far":  # until the test has seen the diagnostic and clears it
            m.header.stamp += rospy.Duration(BIG)
        self.pub_imu.publish(m)

    def on_cmd(self, m):
        with self.lock:
            self.cmds.append((time.time(), m.linear.x, m.angular.z))

    def on_diag(self, m):
        with self.lock:
            for s in m.status:
                self.diags.append((time.time(), s.name, s.level, s.message))

    def on_status(self, m):
        with self.lock:
            self.status.append((time.time(), m))

    def window(self, series, t0, t1):
        with self.lock:
            return [x for x in series if t0 <= x[0] <= t1]


class RealTime(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.relay = Relay()
        devel = Path(ARGS.devel) / "lib/lpv_tracker"
        cls.controller = ros_harness.spawn(
            controller_cmd(["_trigger:=timer", "_initial_pitch_source:=accel",
                            f"_end_stop_duration:={END_STOP}", "odom:=relay/odom",
                            "imu/data_raw:=relay/imu"]),
            ENV, WORK / "controller_rt.log")
        time.sleep(1.0)  # connected before the plant's first message
        cls.plant = ros_harness.spawn(
            [str(devel / "lpv_tracker_plant"), f"_scenario:={SCENARIO}", "_mode:=realtime",
             f"_duration:={REAL_DURATION}"], ENV, WORK / "plant_rt.log")

    @classmethod
    def tearDownClass(cls):
        ros_harness.stop(cls.plant)
        ros_harness.stop(cls.controller)

    def inputs(self, t0, t1):
        return [(lv, m) for _, n, lv, m in self.relay.window(self.relay.diags, t0, t1)
                if n.endswith("inputs")]

    def assert_alive(self):
        self.assertIsNone(self.controller.poll(),
                          "controller exited: " + (WORK / "controller_rt.log").read_text()[-2000:])

    def test_stamps_then_end(self):
        relay = self.relay
        deadline = time.time() + 20
        while time.time() < deadline and not relay.window(relay.cmds, 0, time.time()):
            time.sleep(0.05)
        time.sleep(PHASE)  # odometry stamped 0 for a while
        t_zero = time.time()
        self.assert_alive()
        cmds = relay.window(relay.cmds, 0, t_zero)
        self.assertTrue(cmds and all(v == 0.0 and w == 0.0 for _, v, w in cmds), cmds[:3])
        self.assertTrue(any(lv == 2 and "stamped 0" in m for lv, m in self.inputs(0, t_zero)),
                        self.inputs(0, t_zero)[-3:])
        relay.fault = "pass"
        time.sleep(2.0)
        t1 = time.time()
        moving = relay.window(relay.cmds, t1 - 0.5, t1)
        self.assertTrue(moving and all(v > 0.1 for _, v, _ in moving), moving[:3])
        # the reference began at the first good odometry, not at the epoch
        status = [s for _, s in relay.window(relay.status, t1 - 0.5, t1)]
        self.assertTrue(status and not any(s.reference_finished for s in status))
        self.assertLess(status[-1].reference_time, 3.0)

        for fault, needle, level in (("odom_far", "odometry stamped ahead of the clock", 2),
                                     ("imu_far", "IMU stamped ahead of the clock", 2),
                                     ("odom_back", "odometry out of order", 1)):
            t0 = time.time()
            relay.fault = fault
            # A handshake, not a window: the far stamps go on until the diagnostic names them
            # (a diagnostic is published on every change, so the first stale step shows);
            # the deadline only bounds a failure.
            while time.time() < t0 + 10 * PHASE and not any(
                    lv == level and needle in m for lv, m in self.inputs(t0, time.time())):
                time.sleep(0.01)
            if relay.fault == fault:
                relay.fault = "pass"  # odom_back is a single message; the relay cleared it
            self.assert_alive()
            got = self.inputs(t0, time.time())
            self.assertTrue(any(lv == level and needle in m for lv, m in got), f"{fault}: {got}")
            if level == 2:  # stale for a step or two: braking (at the limits), not chasing
                steps = [s for _, s in relay.window(relay.status, t0, time.time())]
                stale = [k for k, s in enumerate(steps) if s.odom_stale or s.imu_stale]
                self.assertTrue(stale, f"{fault}: no stale step")
                for k in (k for k in stale if k > 0):
                    self.assertLessEqual(steps[k].v_cmd, steps[k - 1].v_cmd + 1e-12)
            t1 = time.time()
            time.sleep(PHASE)
            moving = relay.window(relay.cmds, time.time() - 0.3, time.time())
            self.assertTrue(moving and all(v > 0.05 for _, v, _ in moving),
                            f"{fault}: {moving[:3]}")

        # the end of the reference: a stop, then quiet, and the control diagnostic OK
        deadline = time.time() + 20
        end = None
        t_faults = time.time()  # (the far stamp's step saw the reference "finished")
        while time.time() < deadline and end is None:
            ends = [t for t, s in relay.window(relay.status, t_faults, time.time())
                    if s.reference_finished]
            end = ends[0] if ends else None
            time.sleep(0.1)
        self.assertIsNotNone(end, "the reference never ended")
        time.sleep(END_STOP + 1.5)
        self.assert_alive()
        after = relay.window(relay.cmds, end, time.time())
        self.assertTrue(after, "no stop published after the end")
        last_cmd = after[-1][0]
        self.assertTrue(all(v == 0.0 and w == 0.0 for t, v, w in after if t > end + REACT + 0.2),
                        after[-5:])
        self.assertLess(last_cmd, time.time() - 0.8, "cmd_vel still published after the stop")
        status = [s for _, s in relay.window(relay.status, time.time() - 0.5, time.time())]
        self.assertTrue(status and all(not s.cmd_published and s.reference_end_stop
                                       for s in status))
        control = [(lv, m) for _, n, lv, m in relay.window(relay.diags, last_cmd, time.time())
                   if n.endswith("control")]
        self.assertTrue(control and all(lv == 0 for lv, _ in control), control)
        print(f"end: {len(after)} stop messages over {last_cmd - end:.2f} s after the end, then "
              f"quiet; control diagnostic '{control[-1][1]}'")


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        import rospy

        rospy.init_node("command_safety_test", anonymous=True, disable_signals=True)
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
