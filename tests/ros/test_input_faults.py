#!/usr/bin/env python3
"""Input faults, in real time: the plant runs paper_ramps.yaml, the controller (trigger timer,
as on a robot) reads odom and IMU through a relay in this test, which passes, corrupts (NaN) or
stops them. Each fault must give zero cmd_vel and an ERROR diagnostic naming it; stopping the
IMU stops the robot within the timeout (plus the motors' speed ramp); good input resumes
tracking.

Out-of-order stamps (test_stamps_in_sequence): the relay duplicates messages, replays an old one,
shifts stamps back (a looping rosbag), forward (a clock ahead), or freezes them. cmd_vel stays
finite; late, early and frozen stamps stop the robot with an ERROR diagnostic; duplicates leave
it tracking, and so does a replayed old message (dropped, WARN); the pitch estimate stays near
the plant's true pitch (plant_truth); time going backwards (in order again after stamps ahead of
the clock) resets the Kalman filter instead of corrupting it; tracking resumes when stamps are
in order again."""

import collections
import copy
import math
import subprocess
import sys
import threading
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
# paper_ramps: its reference (47 s) outlasts the fault sequences (~12 s + ~19 s)
SCENARIO = str(Path(ARGS.source) / "config/scenarios/paper_ramps.yaml")
TIMEOUT = 0.1  # [s] imu_timeout = odom_timeout of the controller
REACT = 0.25  # [s] allowed for a fault to reach cmd_vel (relay + timer + loaded machine)
STOP = 0.6  # [s] after the IMU stops the robot is below STOPPED_SPEED (timeout + 3 m/s^2 ramp)
STOPPED_SPEED = 0.03  # [m/s]
MOVING_SPEED = 0.1  # [m/s]
SHIFT = 1.0  # [s] stamps shifted back (a looping rosbag) or forward (a clock ahead)
FUTURE_LONG = 5.0  # [s] one odometry message this far ahead, then none
REPLAY_AGE = 1.0  # [s] age of the message replayed after the current one
REPLAY_PERIOD = 0.5  # [s] between two replayed messages
REPLAY_SKIP = 2  # IMU messages withheld after one stamped before the previous one (the
#                  controller then steps on that sample alone: a reset shows in its status)
OUT_OF_ORDER_WARN = 1.0  # [s] the inputs diagnostic stays WARN after out-of-order odometry
# Kalman pitch vs the plant's true pitch: within PITCH_TOL while cruising with duplicated or
# replayed IMU messages; never beyond PITCH_SANE (the ramps are 30 deg = 0.52 rad). Not checked
# against the truth for a second after a stop: braking / restarting at 3 m/s^2 on a ramp tilts
# the measured gravity by up to 0.3 rad (the filter's transient, with or without stamp faults;
# 0.04-0.11 rad left 1 s after the restart).
PITCH_TOL = 0.05  # [rad]
CRUISE_WINDOW = 0.5  # [s] wall time either side of a status message
CRUISE_PITCH_SPAN = 0.01  # [rad] of true pitch within it: cruising
PITCH_SANE = 1.0  # [rad]
RESET_TOL = 1e-9  # [rad/s], [rad]: right after a reset, bias = kalman_initial_bias (0) and the
#                   Kalman pitch = the accelerometer pitch of the sample it restarted from
RESET_SEEN = 0.1  # [s] a reset shows in tracking_status within this


class Relay:
    """odom -> relay/odom, imu/data_raw -> relay/imu in mode pass | nan | stop (| nan_twist) or a
    stamp fault: dup (each message twice), replay (every REPLAY_PERIOD, the message of
    REPLAY_AGE ago after the current one), shift (stamps - SHIFT), future (stamps + SHIFT),
    future_stop (one message stamped + FUTURE_LONG, then none) and frozen (the stamp of the
    phase's first message on every message)."""

    def __init__(self):
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu

        self.lock = threading.Lock()
        self.imu_mode = "pass"
        self.odom_mode = "pass"
        self.status = []  # (wall time, TrackingStatus)
        self.truth = []  # (wall time, true pitch [rad])
        self.imu_backwards = []  # wall times of IMU messages stamped before the previous one
        self.phases = []  # (wall time, imu mode, odom mode)
        self.stamp_state = {}  # per topic: history, last replay, frozen stamp, future_stop sent
        self.cmds = []  # (wall time, v, omega)
        self.diags = []  # (wall time, level, message)
        self.speeds = []  # (wall time, plant forward speed)
        self.pub_odom = rospy.Publisher("relay/odom", Odometry, queue_size=10, tcp_nodelay=True)
        self.pub_imu = rospy.Publisher("relay/imu", Imu, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("odom", Odometry, self.on_odom, tcp_nodelay=True)
        rospy.Subscriber("imu/data_raw", Imu, self.on_imu, tcp_nodelay=True)
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd, tcp_nodelay=True)
        rospy.Subscriber("diagnostics", DiagnosticArray, self.on_diag)

    def watch_estimates(self):
        """Subscribes tracking_status and plant_truth (not before: a lighter relay for the
        first test, whose staleness checks allow 0.25 s of relay lag)."""
        import rospy
        from lpv_tracker.msg import PlantTruth, TrackingStatus

        rospy.Subscriber("tracking_status", TrackingStatus, self.on_status)
        rospy.Subscriber("plant_truth", PlantTruth, self.on_truth)

    def on_odom(self, m):
        with self.lock:
            self.speeds.append((time.time(), m.twist.twist.linear.x))
            mode = self.odom_mode
        if mode == "nan":
            m.pose.pose.position.x = math.nan
        if mode == "nan_twist":
            m.twist.twist.angular.z = math.nan
        self.forward("odom", self.pub_odom, m, mode)

    def on_imu(self, m):
        mode = self.imu_mode
        if mode == "nan":
            m.angular_velocity.y = math.nan
        self.forward("imu", self.pub_imu, m, mode)

    def forward(self, topic, pub, m, mode):
        """Publishes m (one callback thread per topic) with the stamp fault of `mode`."""
        import rospy

        st = self.stamp_state.setdefault(
            topic, {"history": collections.deque(maxlen=400), "replayed": 0.0, "frozen": None,
                    "sent": False, "skip": 0, "last": None})
        st["history"].append(m)  # as received (the stamp faults below publish a copy)
        if mode != "frozen":
            st["frozen"] = None
        if mode != "future_stop":
            st["sent"] = False
        if mode == "stop" or (mode == "future_stop" and st["sent"]):
            return
        if st["skip"] > 0:
            st["skip"] -= 1
            return
        if mode in ("shift", "future", "future_stop", "frozen"):
            m = copy.copy(m)  # shallow, with its own header
            m.header = copy.copy(m.header)
        if mode == "shift":
            m.header.stamp -= rospy.Duration(SHIFT)
        elif mode == "future":
            m.header.stamp += rospy.Duration(SHIFT)
        elif mode == "future_stop":
            m.header.stamp += rospy.Duration(FUTURE_LONG)
            st["sent"] = True
        elif mode == "frozen":
            if st["frozen"] is None:
                st["frozen"] = m.header.stamp
            m.header.stamp = st["frozen"]
        self.publish(topic, pub, m, st)
        if mode == "dup":
            pub.publish(m)
        now = time.time()
        if mode == "replay" and now - st["replayed"] >= REPLAY_PERIOD:
            old = [h for h in st["history"]
                   if (m.header.stamp - h.header.stamp).to_sec() >= REPLAY_AGE]
            if old:
                self.publish(topic, pub, old[-1], st)
                st["replayed"] = now

    def publish(self, topic, pub, m, st):
        """An IMU message stamped before the previous one is followed by REPLAY_SKIP withheld
        ones: the controller runs a few steps on the reset estimate before the next sample."""
        pub.publish(m)
        if topic == "imu" and st["last"] is not None and m.header.stamp < st["last"]:
            st["skip"] = REPLAY_SKIP
            with self.lock:
                self.imu_backwards.append(time.time())
        st["last"] = m.header.stamp

    def on_status(self, m):
        with self.lock:
            self.status.append((time.time(), m))

    def on_truth(self, m):
        with self.lock:
            self.truth.append((time.time(), m.pitch))

    def on_cmd(self, m):
        with self.lock:
            self.cmds.append((time.time(), m.linear.x, m.angular.z))

    def on_diag(self, m):
        for s in m.status:
            if s.name.endswith("inputs"):
                with self.lock:
                    self.diags.append((time.time(), s.level, s.message))

    def window(self, series, t0, t1):
        with self.lock:
            return [x for x in series if t0 <= x[0] <= t1]


class InputFaults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospy

        devel = Path(ARGS.devel) / "lib/lpv_tracker"
        cls.plant = ros_harness.spawn(
            [str(devel / "lpv_tracker_plant"), f"_scenario:={SCENARIO}", "_mode:=realtime",
             "_duration:=60"], ENV, WORK / "plant.log")
        cls.controller = ros_harness.spawn(
            [str(devel / "lpv_tracker_controller"), f"_scenario:={SCENARIO}",
             "_trigger:=timer", f"_imu_timeout:={TIMEOUT}", f"_odom_timeout:={TIMEOUT}",
             "_diagnostic_period:=0.2", "odom:=relay/odom", "imu/data_raw:=relay/imu"],
            ENV, WORK / "controller.log")
        rospy.init_node("input_fault_relay", anonymous=True, disable_signals=True)
        cls.relay = Relay()

    @classmethod
    def tearDownClass(cls):
        ros_harness.stop(cls.controller)
        ros_harness.stop(cls.plant)

    def phase(self, imu="pass", odom="pass", seconds=1.0):
        self.relay.imu_mode, self.relay.odom_mode = imu, odom
        t0 = time.time()
        self.relay.phases.append((t0, imu, odom))
        time.sleep(seconds)
        return t0, time.time()

    def assert_tracking(self, t0, t1, what, level=0, needle="", diag_react=REACT):
        """Non-zero finite cmd_vel from t0 + REACT, diagnostics of `level` (with `needle`) from
        t0 + diag_react."""
        cmds = self.relay.window(self.relay.cmds, t0 + REACT, t1)
        self.assertGreater(len(cmds), 10, what)
        self.assertTrue(all(math.isfinite(v) and math.isfinite(w) for _, v, w in cmds), what)
        zeros = [(round(t - t0, 3), v) for t, v, _ in cmds if abs(v) <= 1e-3]
        self.assertFalse(zeros, f"{what}: zero cmd_vel at [s after the phase began] {zeros[:5]}")
        diags = self.relay.window(self.relay.diags, t0 + diag_react, t1)
        self.assertTrue(diags and all(lv == level and needle in m for _, lv, m in diags),
                        f"{what}: {diags}")

    def assert_stopped(self, t0, t1, needle, what):
        cmds = self.relay.window(self.relay.cmds, t0 + REACT, t1)
        self.assertGreater(len(cmds), 10, what)
        self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in cmds), f"{what}: {cmds[:5]}")
        diags = self.relay.window(self.relay.diags, t0, t1 + REACT)
        errors = [m for _, level, m in diags if level == 2]
        self.assertTrue(any(needle in m for m in errors), f"{what}: diagnostics {diags}")

    def pitch_errors(self, t0, t1):
        """|Kalman pitch - true pitch| [rad] of the tracking_status messages in [t0, t1], each
        against the newest plant_truth received before it, while cruising: a message is left
        out when the true pitch moves by more than CRUISE_PITCH_SPAN within CRUISE_WINDOW of
        it (a ramp crease, where the paper's filter alone errs by up to 0.09 rad and the
        wall-time pairing of two topics adds the slope's change over their relative lag)."""
        status = self.relay.window(self.relay.status, t0, t1)
        truth = self.relay.window(self.relay.truth, t0 - 1.0, t1 + CRUISE_WINDOW)
        errors, k = [], 0
        for t, s in status:
            while k + 1 < len(truth) and truth[k + 1][0] <= t:
                k += 1
            near = [p for tt, p in truth if abs(tt - t) <= CRUISE_WINDOW]
            if not near or max(near) - min(near) > CRUISE_PITCH_SPAN:
                continue
            if truth and truth[k][0] <= t:
                errors.append(abs(s.pitch_kf - truth[k][1]))
        return errors

    def assert_pitch_near_truth(self, t0, t1, tol, what):
        errors = self.pitch_errors(t0, t1)
        self.assertGreater(len(errors), 5, what)
        self.assertLess(max(errors), tol, f"{what}: pitch error {max(errors):.4f} rad")
        return max(errors)

    def assert_resets(self, t0, t1, count, what):
        """At least `count` IMU messages stamped before the previous one in [t0, t1], each followed
        within RESET_SEEN by a tracking_status of a Kalman filter just reset and re-initialised
        from that sample: bias = kalman_initial_bias (0), pitch = the accelerometer pitch.
        Returns their wall times."""
        times = [t for t in self.relay.imu_backwards if t0 <= t <= t1]
        self.assertGreaterEqual(len(times), count, f"{what}: IMU stamps going backwards")
        for tb in times:
            after = [s for _, s in self.relay.window(self.relay.status, tb, tb + RESET_SEEN)]
            self.assertTrue(any(abs(s.bias) < RESET_TOL and abs(s.pitch_kf - s.pitch_accel) <
                                RESET_TOL for s in after), f"{what}: no Kalman filter reset")
        return times

    def assert_estimates_sane(self, t0, t1):
        status = self.relay.window(self.relay.status, t0, t1)
        self.assertGreater(len(status), 100)
        for _, s in status:
            self.assertTrue(all(math.isfinite(x) for x in (s.pitch_kf, s.pitch_accel, s.bias)))
            self.assertLess(abs(s.pitch_kf), PITCH_SANE)

    def test_faults_in_sequence(self):
        deadline = time.time() + 20
        while time.time() < deadline and not any(v > 0.05 for _, v, _ in self.relay.cmds):
            time.sleep(0.05)
        self.assertTrue(any(v > 0.05 for _, v, _ in self.relay.cmds),
                        "the controller never commanded motion")
        self.assert_tracking(*self.phase(seconds=1.0), "start")

        self.assert_stopped(*self.phase(imu="nan", seconds=0.6), "non-finite IMU", "NaN IMU")
        self.assert_tracking(*self.phase(seconds=1.0), "after NaN IMU")

        t0, t1 = self.phase(imu="stop", seconds=1.0)
        self.assert_stopped(t0, t1, "IMU stale", "IMU stopped")
        speeds = self.relay.window(self.relay.speeds, t0 + STOP, t1)
        self.assertTrue(speeds and all(abs(v) < STOPPED_SPEED for _, v in speeds),
                        f"robot still moving {speeds[:3]}")
        t0, t1 = self.phase(seconds=1.5)
        self.assert_tracking(t0, t1, "after IMU stop")
        speeds = self.relay.window(self.relay.speeds, t1 - 0.3, t1)
        self.assertTrue(speeds and all(v > MOVING_SPEED for _, v in speeds), f"{speeds[:3]}")

        self.assert_stopped(*self.phase(odom="nan", seconds=0.6), "non-finite odometry",
                            "NaN odometry")
        self.assert_tracking(*self.phase(seconds=1.0), "after NaN odometry")
        self.assert_stopped(*self.phase(odom="nan_twist", seconds=0.6), "non-finite odometry",
                            "NaN odometry twist")
        self.assert_tracking(*self.phase(seconds=1.0), "after NaN odometry twist")
        self.assert_stopped(*self.phase(odom="stop", seconds=0.6), "odometry stale",
                            "odometry stopped")
        self.assert_tracking(*self.phase(seconds=1.0), "after odometry stop")

    def test_stamps_in_sequence(self):
        self.relay.watch_estimates()
        deadline = time.time() + 20
        while time.time() < deadline and not (any(v > 0.05 for _, v, _ in self.relay.cmds) and
                                              self.relay.status and self.relay.truth):
            time.sleep(0.05)
        t_start = time.time()
        self.addCleanup(self.write_trace, t_start)
        self.assert_tracking(*self.phase(seconds=1.0), "start")
        figures = {}

        # IMU: duplicates (dt = 0) change nothing
        t0, t1 = self.phase(imu="dup", seconds=1.0)
        self.assert_tracking(t0, t1, "duplicated IMU")
        figures["IMU dup"] = self.assert_pitch_near_truth(t0, t1, PITCH_TOL, "duplicated IMU")
        # after the current IMU message, the one of 1 s ago: older than the newest, dropped
        # (WARN); no reset, no zero command, the estimate stays near the truth
        t0, t1 = self.phase(imu="replay", seconds=1.5)
        self.assertGreaterEqual(len([t for t in self.relay.imu_backwards if t0 <= t <= t1]), 2,
                                "the relay replayed no IMU message")
        self.assert_tracking(t0, t1, "replayed IMU", level=1, needle="IMU out of order")
        figures["IMU replay"] = self.assert_pitch_near_truth(t0, t1, PITCH_TOL, "replayed IMU")
        speeds = self.relay.window(self.relay.speeds, t0 + REACT, t1)
        self.assertTrue(speeds and all(v > MOVING_SPEED for _, v in speeds),
                        f"replayed IMU stopped the robot {speeds[:3]}")
        self.assert_tracking(*self.phase(seconds=1.6), "after replayed IMU",
                             diag_react=OUT_OF_ORDER_WARN + REACT)
        # stamps 1 s late (a looping bag without its clock): dropped, then stale
        self.assert_stopped(*self.phase(imu="shift", seconds=0.6), "IMU stale", "IMU 1 s late")
        self.assert_tracking(*self.phase(seconds=1.6), "after late IMU",
                             diag_react=OUT_OF_ORDER_WARN + REACT)
        # stamps 1 s early (a clock ahead): not fresh either; in order again, the newest stamp
        # ahead of the clock = time going backwards: the Kalman filter resets
        self.assert_stopped(*self.phase(imu="future", seconds=0.6), "IMU stamped ahead",
                            "IMU 1 s early")
        t0, t1 = self.phase(seconds=1.0)
        self.assert_tracking(t0, t1, "after early IMU")
        self.assert_resets(t0, t1, 1, "after early IMU")
        # a frozen stamp (dt = 0: the estimate is kept): stale after imu_timeout
        self.assert_stopped(*self.phase(imu="frozen", seconds=0.6), "IMU stale", "frozen IMU")
        self.assert_tracking(*self.phase(seconds=1.0), "after frozen IMU stamp")
        self.assert_estimates_sane(t_start, time.time())

        # odometry: duplicates change nothing; an old message after the current one is dropped
        # (WARN), never used as the newest pose
        self.assert_tracking(*self.phase(odom="dup", seconds=1.0), "duplicated odometry")
        self.assert_tracking(*self.phase(odom="replay", seconds=1.5), "replayed odometry",
                             level=1, needle="out of order")
        self.assert_tracking(*self.phase(seconds=1.6), "after replayed odometry",
                             diag_react=OUT_OF_ORDER_WARN + REACT)
        self.assert_stopped(*self.phase(odom="shift", seconds=0.6), "odometry stale",
                            "odometry 1 s late")
        # (the late messages were older than the newest: dropped, WARN for a while)
        self.assert_tracking(*self.phase(seconds=1.6), "after late odometry",
                             diag_react=OUT_OF_ORDER_WARN + REACT)
        self.assert_stopped(*self.phase(odom="future", seconds=0.6), "odometry stamped ahead",
                            "odometry 1 s early")
        self.assert_tracking(*self.phase(seconds=1.0), "after early odometry")
        # one message 5 s ahead, then none: must not count as fresh for 5 s
        self.assert_stopped(*self.phase(odom="future_stop", seconds=0.6),
                            "odometry stamped ahead", "odometry 5 s early, then stopped")
        self.assert_tracking(*self.phase(seconds=1.0), "after early odometry and stop")
        self.assert_estimates_sane(t_start, time.time())
        status = self.relay.window(self.relay.status, t_start, time.time())
        print("max |pitch_kf - true pitch| [rad]: " +
              ", ".join(f"{k} {v:.4f}" for k, v in figures.items()) +
              f"; max |e2| {max(abs(s.e2) for _, s in status):.3f} m")

    def write_trace(self, t_start):
        """WORK/stamp_faults_trace.csv: every tracking_status since t_start with the phase's
        modes and the true pitch, for a look at a failure."""
        status = self.relay.window(self.relay.status, t_start, time.time())
        with open(WORK / "stamp_faults_trace.csv", "w") as f:
            f.write("wall_time,imu_mode,odom_mode,pitch_kf,pitch_accel,pitch_true,bias,v_cmd,e2\n")
            truth, k, ph = self.relay.truth, 0, 0
            for t, s in status:
                while k + 1 < len(truth) and truth[k + 1][0] <= t:
                    k += 1
                while ph + 1 < len(self.relay.phases) and self.relay.phases[ph + 1][0] <= t:
                    ph += 1
                _, im, od = self.relay.phases[ph] if self.relay.phases else (0, "", "")
                f.write(f"{t:.4f},{im},{od},{s.pitch_kf:.5f},{s.pitch_accel:.5f},"
                        f"{truth[k][1] if truth else math.nan:.5f},{s.bias:.5f},"
                        f"{s.v_cmd:.4f},{s.e2:.4f}\n")


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
