#!/usr/bin/env python3
"""The controller's IMU input on a real roscore, in lockstep (deterministic): the plant runs
short_test.yaml, the controller reads imu/data_raw through a relay in this test. Three runs:

  plain    the relay passes the IMU on (the reference run);
  rotated  the relay re-expresses each sample in a frame `imu_mount` rotated by yaw 90 deg and
           roll 180 deg (upside down), and this test publishes that mounting as the static
           transform base_link -> imu_mount: the controller rotates the samples back and its
           pitch estimates and commands are the plain run's;
  faults   ten samples of 1e308 (every third sample from t = 1 s) are rejected and counted
           (TrackingStatus.imu_out_of_range), the commanded speed and the pitch stay the plain
           run's; then ten in-range but absurd samples (30 rad/s nose up, 150 m/s^2 forward)
           throw the Kalman pitch off, and it is back within RECOVERED_TOL of the plant's true
           pitch RECOVERY_TIME after them (the bound of docs/ros.md);
  unknown  the relay names a frame tf does not know: every sample is rejected and counted
           (TrackingStatus.imu_mounting_unknown), cmd_vel stays zero, a WARN names the frames."""

import math
import sys
import threading
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = str(Path(ARGS.source) / "config/scenarios/short_test.yaml")
DURATION = 8.0  # [s] of simulation (the push of short_test.yaml comes at 8.5 s)
HUGE = 1e308
HUGE_SAMPLES = range(100, 130, 3)  # indices of the IMU messages replaced (10, from t = 1 s)
ABSURD_SAMPLES = range(500, 510)  # in range, absurd: at t = 5 s, on flat ground
ABSURD_RATE = 30.0  # [rad/s] nose up (gyro_range: 2000 deg/s = 34.9 rad/s)
ABSURD_ACCEL = 150.0  # [m/s^2] forward (accel_range: 16 g = 156.9 m/s^2)
SAME_TOL = 1e-6  # [rad], [m/s] rotated run vs plain run (rounding of the two rotations)
SPEED_TOL = 0.01  # [m/s] faults run vs plain run while 1e308 samples are rejected
PITCH_TOL = 0.05  # [rad] faults run vs plain run, same window (missing samples on the hump)
RECOVERY_TIME = 1.5  # [s] after the last absurd sample
RECOVERED_TOL = 0.05  # [rad] Kalman pitch vs the plant's true pitch (noise and motion included)
UNKNOWN_DURATION = 2.0  # [s] of simulation of the run in an unknown IMU frame
MODE_PARAMS = {"rotated": ["_imu_frame:=imu_mount"], "unknown": ["_tf_timeout:=0.2"]}
# base_link -> imu_mount: yaw 90 deg, then roll 180 deg (upside down); quaternion (x, y, z, w)
MOUNT_Q = (math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0)


def rotation(q):
    """3x3 rotation matrix (rows) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def to_sensor(r, v):
    """R^T v: a body-axes vector in the sensor's axes (body = R sensor)."""
    return [sum(r[i][j] * v[i] for i in range(3)) for j in range(3)]


class Relay:
    """imu/data_raw -> relay/imu in mode plain | rotated | faults; collects tracking_status and
    plant_truth by stamp."""

    def __init__(self):
        import rospy
        from lpv_tracker.msg import PlantTruth, TrackingStatus
        from sensor_msgs.msg import Imu

        self.lock = threading.Lock()
        self.mode = "plain"
        self.n = 0
        self.status = {}  # stamp [ns] -> TrackingStatus
        self.truth = {}  # stamp [ns] -> true pitch [rad]
        self.stamps = {}  # IMU message index -> stamp [ns]
        self.r = rotation(MOUNT_Q)
        self.pub = rospy.Publisher("relay/imu", Imu, queue_size=1000, tcp_nodelay=True)
        rospy.Subscriber("imu/data_raw", Imu, self.on_imu, tcp_nodelay=True, queue_size=1000)
        rospy.Subscriber("tracking_status", TrackingStatus, self.on_status, queue_size=10000)
        rospy.Subscriber("plant_truth", PlantTruth, self.on_truth, queue_size=10000)

    def start(self, mode):
        with self.lock:
            self.mode, self.n = mode, 0
            self.status, self.truth, self.stamps = {}, {}, {}

    def on_imu(self, m):
        with self.lock:
            n, mode = self.n, self.mode
            self.n += 1
            self.stamps[n] = m.header.stamp.to_nsec()
        a, w = m.linear_acceleration, m.angular_velocity
        if mode == "unknown":
            m.header.frame_id = "imu_nowhere"
        if mode == "rotated":
            a.x, a.y, a.z = to_sensor(self.r, [a.x, a.y, a.z])
            w.x, w.y, w.z = to_sensor(self.r, [w.x, w.y, w.z])
            m.header.frame_id = "imu_mount"
        elif mode == "faults" and n in HUGE_SAMPLES:
            if n % 2:
                a.x = -HUGE
            else:
                w.y = HUGE
        elif mode == "faults" and n in ABSURD_SAMPLES:
            a.x, w.y = ABSURD_ACCEL, -ABSURD_RATE  # FLU: nose up is a negative y rate
        self.pub.publish(m)

    def on_status(self, m):
        with self.lock:
            self.status[m.header.stamp.to_nsec()] = m

    def on_truth(self, m):
        with self.lock:
            self.truth[m.header.stamp.to_nsec()] = m.pitch

    def take(self):
        with self.lock:
            return dict(self.status), dict(self.truth), dict(self.stamps)


class ImuFrames(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospy
        from geometry_msgs.msg import TransformStamped
        from tf2_msgs.msg import TFMessage

        rospy.set_param("/use_sim_time", True)  # as sim.launch (the nodes read it at start)
        rospy.init_node("imu_relay", anonymous=True, disable_signals=True)
        cls.relay = Relay()
        cls.tf_pub = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "base_link", "imu_mount"
        t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, \
            t.transform.rotation.w = MOUNT_Q
        cls.tf_pub.publish(TFMessage(transforms=[t]))
        cls.runs = {mode: cls.run_once(mode) for mode in ("plain", "rotated", "faults", "unknown")}

    @classmethod
    def run_once(cls, mode):
        devel = Path(ARGS.devel) / "lib/lpv_tracker"
        cls.relay.start(mode)
        controller = ros_harness.spawn(
            [str(devel / "lpv_tracker_controller"), f"_scenario:={SCENARIO}", "_trigger:=odom",
             "_sync_imu:=true", "_initial_pitch_source:=odom", "_queue_size:=10000",
             "imu/data_raw:=relay/imu"] + MODE_PARAMS.get(mode, []),
            ENV, WORK / f"controller_{mode}.log")
        try:
            # start_delay: the relay's connection to the controller is up before the first state
            rc = ros_harness.run_to_end(
                [str(devel / "lpv_tracker_plant"), f"_scenario:={SCENARIO}", "_mode:=lockstep",
                 f"_duration:={UNKNOWN_DURATION if mode == 'unknown' else DURATION}",
                 "_start_delay:=1.0", "_end_delay:=0.3"],
                ENV, WORK / f"plant_{mode}.log", timeout=90)
        finally:
            ros_harness.stop(controller)
        log = (WORK / f"plant_{mode}.log").read_text()
        assert rc == 0, f"{mode}: plant exit {rc}: {log[-2000:]}"
        status, truth, stamps = cls.relay.take()
        assert len(status) > 150, f"{mode}: {len(status)} tracking_status messages"
        return status, truth, stamps, (WORK / f"controller_{mode}.log").read_text()

    def common(self, a, b):
        stamps = sorted(set(a) & set(b))
        self.assertGreater(len(stamps), 700)
        return stamps

    def test_rotated_imu_gives_the_plain_pitch_and_commands(self):
        plain, rotated = self.runs["plain"][0], self.runs["rotated"][0]
        worst = {"pitch_kf": 0.0, "pitch_accel": 0.0, "bias": 0.0, "v_cmd": 0.0}
        for t in self.common(plain, rotated):
            for k in worst:
                worst[k] = max(worst[k], abs(getattr(rotated[t], k) - getattr(plain[t], k)))
        print(f"rotated vs plain, largest differences: {worst}")
        self.assertTrue(all(v < SAME_TOL for v in worst.values()), worst)
        self.assertEqual(max(s.imu_mounting_unknown for s in rotated.values()), 0)
        self.assertGreater(max(abs(s.pitch_kf) for s in plain.values()), 0.1)  # the hump

    def test_an_imu_in_an_unknown_frame_is_rejected_naming_it(self):
        status, _, stamps, log = self.runs["unknown"]
        self.assertIn("no IMU mounting base_link <- imu_nowhere in tf", log)
        self.assertEqual(max(s.imu_mounting_unknown for s in status.values()), len(stamps))
        # (initial_pitch_source odom: the pitch counts as fresh for imu_timeout after the start)
        after = [s for t, s in status.items() if t > min(status) + 2 * 10**8]
        self.assertGreater(len(after), 100)
        self.assertTrue(all(s.v_cmd == 0.0 and s.imu_stale for s in after))

    def test_huge_samples_are_rejected_counted_and_change_nothing(self):
        plain, (faults, _, stamps, log) = self.runs["plain"][0], self.runs["faults"]
        last = faults[max(faults)]
        self.assertEqual(last.imu_out_of_range, len(HUGE_SAMPLES))
        self.assertIn("beyond ~accel_range", log)
        t0, t1 = stamps[HUGE_SAMPLES[0]], stamps[ABSURD_SAMPLES[0]]
        window = [t for t in self.common(plain, faults) if t0 <= t < t1]
        self.assertGreater(len(window), 300)
        dv = max(abs(faults[t].v_cmd - plain[t].v_cmd) for t in window)
        dp = max(abs(faults[t].pitch_kf - plain[t].pitch_kf) for t in window)
        print(f"1e308 samples: largest |v_cmd - plain| {dv:.2e} m/s, |pitch_kf - plain| {dp:.2e} "
              "rad")
        self.assertLess(dv, SPEED_TOL)
        self.assertLess(dp, PITCH_TOL)
        self.assertFalse(any(faults[t].tilt_clamped for t in window))
        self.assertTrue(all(faults[t].v_cmd > 0.1 for t in window if t > t0 + 10**8))

    def test_kalman_recovers_from_absurd_in_range_samples(self):
        faults, truth, stamps, _ = self.runs["faults"]
        t_last = stamps[ABSURD_SAMPLES[-1]]
        err = {t: abs(s.pitch_kf - truth[t]) for t, s in faults.items() if t in truth}
        during = [e for t, e in err.items() if t_last <= t < t_last + 0.5e9]
        after = [e for t, e in err.items() if t >= t_last + RECOVERY_TIME * 1e9]
        self.assertGreater(max(during), 1.0)  # thrown off
        self.assertGreater(len(after), 50)
        print(f"absurd samples: Kalman pitch off by up to {max(during):.2f} rad, "
              f"{max(after):.4f} rad from {RECOVERY_TIME} s after them")
        self.assertLess(max(after), RECOVERED_TOL)


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
