#!/usr/bin/env python3
"""Input faults, in real time: the plant runs paper_ramps.yaml, the controller (trigger timer,
as on a robot) reads odom and IMU through a relay in this test, which passes, corrupts (NaN) or
stops them. Each fault must give zero cmd_vel and an ERROR diagnostic naming it; stopping the
IMU stops the robot; good input resumes tracking.

Handshakes, not windows: each phase waits until its reaction shows (the first zero or non-zero
cmd_vel, the diagnostic that names the fault, the robot stopped or moving; REACTION_LIMIT only
bounds a failure) and then holds for the phase's duration, over which the reaction must last.
How fast the controller reacts is the business of the ROS-free tests (tests/node), which run
on stamps, not on this machine's scheduling.

Out-of-order stamps (test_stamps_in_sequence): the relay duplicates messages, replays an old one,
shifts stamps back (a looping rosbag), forward (a clock ahead), or freezes them. cmd_vel stays
finite; late, early and frozen stamps stop the robot with an ERROR diagnostic; duplicates leave
it tracking, and so does a replayed old message (dropped, WARN); the pitch estimate stays near
the plant's true pitch (plant_truth); time going backwards (in order again after stamps ahead of
the clock) resets the estimators, counted in TrackingStatus.imu_time_resets (a replayed old
sample is dropped, not a reset); tracking resumes when stamps are in order again."""

import collections
import copy
import math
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
# [s] imu_timeout = odom_timeout of the controller: long enough for this test's Python relay,
# which lags the plant by 0.1-0.3 s at load 25 (duplicating every IMU message), and shorter than
# the stamp faults (1 s): staleness itself is tested on stamps, in tests/node
TIMEOUT = 0.5
REACTION_LIMIT = 10.0  # [s] a reaction not seen by then is a failure (only bounds a failure)
STOPPED_SPEED = 0.03  # [m/s]
MOVING_SPEED = 0.1  # [m/s]
SHIFT = 1.0  # [s] stamps shifted back (a looping rosbag) or forward (a clock ahead)
FUTURE_LONG = 5.0  # [s] one odometry message this far ahead, then none
REPLAY_AGE = 1.0  # [s] age of the message replayed after the current one
REPLAY_PERIOD = 0.5  # [s] between two replayed messages
# Kalman pitch vs the plant's true pitch: within PITCH_TOL while cruising with duplicated or
# replayed IMU messages; never beyond PITCH_SANE (the ramps are 30 deg = 0.52 rad). Not checked
# against the truth for a second after a stop: braking / restarting at 3 m/s^2 on a ramp tilts
# the measured gravity by up to 0.3 rad (the filter's transient, with or without stamp faults;
# 0.04-0.11 rad left 1 s after the restart).
PITCH_TOL = 0.05  # [rad]
CRUISE_WINDOW = 0.5  # [s] wall time either side of a status message
CRUISE_PITCH_SPAN = 0.01  # [rad] of true pitch within it: cruising
CRUISE_SAMPLES = 20  # a pitch check's phase lasts until it has this many cruising messages
PITCH_SANE = 1.0  # [rad]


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
                    "sent": False, "last": None})
        st["history"].append(m)  # as received (the stamp faults below publish a copy)
        if mode != "frozen":
            st["frozen"] = None
        if mode != "future_stop":
            st["sent"] = False
        if mode == "stop" or (mode == "future_stop" and st["sent"]):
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
        """Publishes m, noting the wall time of an IMU message stamped before the previous one."""
        pub.publish(m)
        if topic == "imu" and st["last"] is not None and m.header.stamp < st["last"]:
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

    def await_reaction(self, seen, what):
        """Polls seen() until it returns a wall time (the reaction) and returns it; fails after
        REACTION_LIMIT."""
        deadline = time.time() + REACTION_LIMIT
        while True:
            t = seen()
            if t is not None:
                return t
            self.assertLess(time.time(), deadline, f"{what}: no reaction in {REACTION_LIMIT} s")
            time.sleep(0.01)

    def first(self, series, t0, pred):
        """The wall time of the first element of series at or after t0 satisfying pred."""
        with self.relay.lock:
            items = list(series)
        return next((x[0] for x in items if x[0] >= t0 and pred(x)), None)

    def start(self, imu="pass", odom="pass"):
        self.relay.imu_mode, self.relay.odom_mode = imu, odom
        t0 = time.time()
        self.relay.phases.append((t0, imu, odom))
        return t0

    def tracking_phase(self, what, imu="pass", odom="pass", seconds=1.0, level=0, needle="",
                       until=None):
        """Sets the modes; once a non-zero cmd_vel and a diagnostic of `level` (with `needle`)
        came after that, holds `seconds` (and then on until `until(reaction)` is true, if
        given): over them every cmd_vel is finite and non-zero, every diagnostic of `level`
        with `needle` (for a WARN: OK or that WARN, as the WARN's hold may end between two
        faults the relay spaces in its own time). Returns (t0, reaction, t1) in wall time."""
        t0 = self.start(imu, odom)
        relay = self.relay

        def seen():
            t_cmd = self.first(relay.cmds, t0, lambda c: abs(c[1]) > 1e-3)
            t_diag = self.first(relay.diags, t0, lambda d: d[1] == level and needle in d[2])
            return None if t_cmd is None or t_diag is None else max(t_cmd, t_diag)

        t_r = self.await_reaction(seen, what)
        time.sleep(seconds)
        if until is not None:
            self.await_reaction(lambda: time.time() if until(t_r) else None, what)
        t1 = time.time()
        cmds = relay.window(relay.cmds, t_r, t1)
        self.assertGreater(len(cmds), 10, what)
        self.assertTrue(all(math.isfinite(v) and math.isfinite(w) for _, v, w in cmds), what)
        zeros = [(round(t - t_r, 3), v) for t, v, _ in cmds if abs(v) <= 1e-3]
        self.assertFalse(zeros, f"{what}: zero cmd_vel at [s after the reaction] {zeros[:5]}")
        diags = relay.window(relay.diags, t_r, t1)
        self.assertTrue(diags and all((lv == level and needle in m) or (level == 1 and lv == 0)
                                      for _, lv, m in diags), f"{what}: {diags}")
        return t0, t_r, t1

    def stopped_phase(self, what, needle, imu="pass", odom="pass", seconds=0.6):
        """Sets the modes; once a zero cmd_vel and an ERROR diagnostic with `needle` came after
        that, holds `seconds`: from the first zero cmd_vel on, every one is zero. Returns
        (t0, first zero cmd_vel, t1)."""
        t0 = self.start(imu, odom)
        relay = self.relay
        zero = lambda c: c[1] == 0.0 and c[2] == 0.0  # noqa: E731

        def seen():
            t_zero = self.first(relay.cmds, t0, zero)
            t_diag = self.first(relay.diags, t0, lambda d: d[1] == 2 and needle in d[2])
            return None if t_zero is None or t_diag is None else max(t_zero, t_diag)

        self.await_reaction(seen, what)
        t_zero = self.first(relay.cmds, t0, zero)
        time.sleep(seconds)
        t1 = time.time()
        cmds = relay.window(relay.cmds, t_zero, t1)
        self.assertGreater(len(cmds), 10, what)
        self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in cmds), f"{what}: {cmds[:5]}")
        return t0, t_zero, t1

    def await_speed(self, t0, pred, seconds, what):
        """Once the plant's forward speed satisfies pred after t0, holds `seconds`, over which
        every speed must satisfy it."""
        relay = self.relay
        t_s = self.await_reaction(lambda: self.first(relay.speeds, t0, lambda x: pred(x[1])),
                                  what)
        time.sleep(seconds)
        speeds = relay.window(relay.speeds, t_s, time.time())
        self.assertTrue(speeds and all(pred(v) for _, v in speeds), f"{what}: {speeds[:5]}")

    def time_resets(self, t):
        """TrackingStatus.imu_time_resets of the newest status received before wall time t."""
        before = self.relay.window(self.relay.status, 0.0, t)
        return before[-1][1].imu_time_resets if before else 0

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

    def cruising(self, t_r):
        """For tracking_phase's `until`: CRUISE_SAMPLES cruising status messages since t_r."""
        return len(self.pitch_errors(t_r, time.time() - CRUISE_WINDOW)) >= CRUISE_SAMPLES

    def assert_pitch_near_truth(self, t0, t1, tol, what):
        errors = self.pitch_errors(t0, t1)
        self.assertGreaterEqual(len(errors), CRUISE_SAMPLES, what)
        self.assertLess(max(errors), tol, f"{what}: pitch error {max(errors):.4f} rad")
        return max(errors)

    def assert_resets(self, t0, count, what):
        """At least `count` IMU messages stamped before the previous one since t0, and the
        controller's count of estimator resets (imu_time_resets) up by `count` since t0 (a
        handshake: waits for a status that shows it). Returns the status's wall time."""
        relay = self.relay
        before = self.time_resets(t0)

        def seen():
            with relay.lock:
                backwards = len([t for t in relay.imu_backwards if t >= t0])
            if backwards < count:
                return None
            return self.first(relay.status, t0, lambda x: x[1].imu_time_resets >= before + count)

        return self.await_reaction(seen, f"{what}: {count} estimator reset(s)")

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
        self.tracking_phase("start")

        self.stopped_phase("NaN IMU", "non-finite IMU", imu="nan")
        self.tracking_phase("after NaN IMU")

        _, t_zero, _ = self.stopped_phase("IMU stopped", "IMU stale", imu="stop", seconds=0.3)
        self.await_speed(t_zero, lambda v: abs(v) < STOPPED_SPEED, 0.5, "IMU stopped: robot")
        _, t_r, _ = self.tracking_phase("after IMU stop", seconds=0.3)
        self.await_speed(t_r, lambda v: v > MOVING_SPEED, 0.5, "after IMU stop: robot")

        self.stopped_phase("NaN odometry", "non-finite odometry", odom="nan")
        self.tracking_phase("after NaN odometry")
        self.stopped_phase("NaN odometry twist", "non-finite odometry", odom="nan_twist")
        self.tracking_phase("after NaN odometry twist")
        self.stopped_phase("odometry stopped", "odometry stale", odom="stop")
        self.tracking_phase("after odometry stop")

    def test_stamps_in_sequence(self):
        self.relay.watch_estimates()
        deadline = time.time() + 20
        while time.time() < deadline and not (any(v > 0.05 for _, v, _ in self.relay.cmds) and
                                              self.relay.status and self.relay.truth):
            time.sleep(0.05)
        t_start = time.time()
        self.addCleanup(self.write_trace, t_start)
        self.tracking_phase("start")
        figures = {}

        # IMU: duplicates (dt = 0) change nothing
        _, t_r, t1 = self.tracking_phase("duplicated IMU", imu="dup", until=self.cruising)
        figures["IMU dup"] = self.assert_pitch_near_truth(t_r, t1, PITCH_TOL, "duplicated IMU")
        # after the current IMU message, the one of 1 s ago: older than the newest, dropped
        # (WARN), not a reset; no zero command, the estimate stays near the truth
        t0, t_r, t1 = self.tracking_phase("replayed IMU", imu="replay", seconds=1.5, level=1,
                                          needle="IMU out of order", until=self.cruising)
        self.assertGreaterEqual(len([t for t in self.relay.imu_backwards if t0 <= t <= t1]), 2,
                                "the relay replayed no IMU message")
        self.assertEqual(self.time_resets(t1), self.time_resets(t0), "replayed IMU: a reset")
        figures["IMU replay"] = self.assert_pitch_near_truth(t_r, t1, PITCH_TOL, "replayed IMU")
        speeds = self.relay.window(self.relay.speeds, t_r, t1)
        self.assertTrue(speeds and all(v > MOVING_SPEED for _, v in speeds),
                        f"replayed IMU stopped the robot {speeds[:3]}")
        self.tracking_phase("after replayed IMU")  # once the WARN's hold ended
        # stamps 1 s late (a looping bag without its clock): dropped, then stale
        self.stopped_phase("IMU 1 s late", "IMU stale", imu="shift")
        self.tracking_phase("after late IMU")
        # stamps 1 s early (a clock ahead): not fresh either; in order again, the newest stamp
        # ahead of the clock = time going backwards: the estimators reset (counted)
        self.stopped_phase("IMU 1 s early", "IMU stamped ahead", imu="future")
        t0 = self.start()
        self.assert_resets(t0, 1, "after early IMU")
        self.tracking_phase("after early IMU")
        # a frozen stamp (dt = 0: the estimate is kept): stale after imu_timeout
        self.stopped_phase("frozen IMU", "IMU stale", imu="frozen")
        self.tracking_phase("after frozen IMU stamp")
        self.assert_estimates_sane(t_start, time.time())

        # odometry: duplicates change nothing; an old message after the current one is dropped
        # (WARN), never used as the newest pose
        self.tracking_phase("duplicated odometry", odom="dup")
        self.tracking_phase("replayed odometry", odom="replay", seconds=1.5, level=1,
                            needle="out of order")
        self.tracking_phase("after replayed odometry")
        self.stopped_phase("odometry 1 s late", "odometry stale", odom="shift")
        # (the late messages were older than the newest: dropped, WARN for a while)
        self.tracking_phase("after late odometry")
        self.stopped_phase("odometry 1 s early", "odometry stamped ahead", odom="future")
        self.tracking_phase("after early odometry")
        # one message 5 s ahead, then none: must not count as fresh for 5 s
        self.stopped_phase("odometry 5 s early, then stopped", "odometry stamped ahead",
                           odom="future_stop")
        self.tracking_phase("after early odometry and stop")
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
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
