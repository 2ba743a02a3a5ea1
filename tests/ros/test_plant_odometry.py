#!/usr/bin/env python3
"""The plant as a diff-drive base: sim.launch in lockstep on config/scenarios/short_test.yaml
(a 15 deg hump, a side push), recorded.

1. odom_source:=wheels publish_tf:=false while this test owns odom -> base_link (it broadcasts a
   known transform on /tf): no /tf message of the plant holds odom -> base_link (seen live and
   in the bag), its wheel transforms are there; /odom is the planar wheel odometry: stamps equal
   to ground_truth/odom's, equal at t = 0, z constant and no pitch, its twist the encoder rates,
   and its travelled distance longer than the truth's by what the hump predicts (wheel distance
   = ground distance / cos(theta)), the position error bounded; joint_states carry the URDF's
   joint names; the run equals lpv_sim --pose-source odometry.
2. odom_source:=wheels_tilt (publish_tf default): the plant's odom -> base_link is the /odom
   pose at every step; the tilt-corrected odometry climbs the hump's height, comes back down
   and travels the truth's distance; the run equals lpv_sim --pose-source odometry-tilt."""

import math
import subprocess
import sys
import threading
import time
import unittest
import xml.etree.ElementTree as ET
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIO = Path(ARGS.source) / "config/scenarios/short_test.yaml"
LAUNCH = Path(ARGS.source) / "ros/launch/sim.launch"
URDF = Path(ARGS.source) / "ros/urdf/lpv_robot.urdf"
LPV_SIM = Path(ARGS.devel).parent / "src/apps/lpv_sim"
STEPS = 1150  # duration 11.5 s / control_dt 0.01 s
WHEEL_R, TRACK = 0.075, 0.34  # config/robots/default.yaml [m]
OWNED = (100.0, -50.0)  # [m] the translation of this test's odom -> base_link
RTOL = 0.01  # ROS lockstep vs lpv_sim, relative, on rms_e1..e3 (as test_sim_lockstep)
E_TOL = 1e-6  # [m, rad] ROS vs lpv_sim tracking errors at every step
MAX_DRIFT = 0.15  # [m] wheel odometry vs truth, anywhere on the run
HUMP_HEIGHT = 0.4 * math.sin(math.radians(15))  # [m] 0.1035: the 0.4 m climb at 15 deg
EXTRA_TOL = 0.01  # [m] planar odometry's extra distance vs the hump's prediction (slip)
TILT_Z_TOL = 0.01  # [m] tilt-corrected odometry's rise and final z vs the truth's
TILT_DISTANCE_TOL = 0.01  # [m] its travelled distance vs the truth's


def urdf_wheel_joints():
    root = ET.parse(URDF).getroot()
    return [j.get("name") for j in root.findall("joint") if j.get("type") == "continuous"]


class TfWatch:
    """Subscribes /tf (every message kept); with `own`, broadcasts OWNED as odom -> base_link at
    50 Hz, as a localisation node would."""

    def __init__(self, own):
        import rospy
        from tf2_msgs.msg import TFMessage

        self.lock = threading.Lock()
        self.plant_msgs = []  # the plant's /tf messages: lists of (parent, child, x, y)
        self.owned = 0
        self.sub = rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=None)
        self.pub = rospy.Publisher("/tf", TFMessage, queue_size=100) if own else None
        self.running = own
        self.thread = threading.Thread(target=self.broadcast, daemon=True)
        if own:
            self.thread.start()

    def broadcast(self):
        import rospy
        from geometry_msgs.msg import TransformStamped
        from tf2_msgs.msg import TFMessage

        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "odom", "base_link"
        t.transform.translation.x, t.transform.translation.y = OWNED
        t.transform.rotation.w = 1.0
        while self.running:
            t.header.stamp = rospy.Time.from_sec(time.time())  # wall time: not the sim clock
            self.pub.publish(TFMessage(transforms=[t]))
            time.sleep(0.02)

    def on_tf(self, m):
        tfs = [(t.header.frame_id, t.child_frame_id, t.transform.translation.x,
                t.transform.translation.y) for t in m.transforms]
        with self.lock:
            if tfs and all((x, y) == OWNED for _, _, x, y in tfs):
                self.owned += 1
            else:
                self.plant_msgs.append(tfs)

    def close(self):
        self.running = False
        self.sub.unregister()
        if self.pub:
            self.pub.unregister()


def launch(name, extra, own_tf):
    """A recorded lockstep run of sim.launch; (exit status, log text, bag path, TfWatch)."""
    bag = WORK / f"{name}.bag"
    if bag.exists():
        bag.unlink()
    watch = TfWatch(own_tf)
    try:
        rc = ros_harness.run_to_end(
            ["roslaunch", "-p", str(PORT), str(LAUNCH), f"scenario:={SCENARIO}",
             "mode:=lockstep", "record:=true", f"bag:={bag}"] + extra,
            ENV, WORK / f"{name}.log", timeout=80)
    finally:
        watch.close()
    return rc, (WORK / f"{name}.log").read_text(), bag, watch


def read_bag(bag):
    """{topic: [messages]} of the plant's state topics."""
    import rosbag

    topics = ["/odom", "/ground_truth/odom", "/joint_states", "/tf", "/diagnostics"]
    out = {t: [] for t in topics}
    with rosbag.Bag(str(bag)) as b:
        for topic, msg, _ in b.read_messages(topics=topics):
            out[topic].append(msg)
    return out


def xy_length(msgs):
    p = [(m.pose.pose.position.x, m.pose.pose.position.y) for m in msgs]
    return sum(math.dist(a, b) for a, b in zip(p, p[1:]))


def pitch_of(q):
    """asin(x_b . z_world) of a quaternion, + = nose up."""
    return math.asin(max(-1.0, min(1.0, 2 * (q.x * q.z - q.w * q.y))))


def hump_extra(truth):
    """The wheel distance minus the ground distance over the truth's steps [m]:
    sum of |dxy| (1 / cos(theta) - 1), theta the mean pitch of the step."""
    extra = 0.0
    for a, b in zip(truth, truth[1:]):
        pa, pb = a.pose.pose, b.pose.pose
        th = 0.5 * (pitch_of(pa.orientation) + pitch_of(pb.orientation))
        d = math.dist((pa.position.x, pa.position.y), (pb.position.x, pb.position.y))
        extra += d * (1 / math.cos(th) - 1)
    return extra


class PlantOdometry(unittest.TestCase):
    def check_common(self, rc, log, bag):
        """Exit 0; odom and the truth STEPS messages each, same stamps, equal at t = 0; the
        joint names; odom's twist = the encoder rates. Returns the bag's messages."""
        self.assertEqual(rc, 0, log[-3000:])
        msgs = read_bag(bag)
        odom, truth = msgs["/odom"], msgs["/ground_truth/odom"]
        self.assertEqual(len(odom), STEPS)
        self.assertEqual(len(truth), STEPS)
        self.assertEqual([m.header.stamp for m in odom], [m.header.stamp for m in truth])
        self.assertEqual((truth[0].header.frame_id, truth[0].child_frame_id),
                         ("odom", "base_link"))
        p0, q0 = odom[0].pose.pose.position, truth[0].pose.pose.position
        self.assertLess(math.dist((p0.x, p0.y, p0.z), (q0.x, q0.y, q0.z)), 1e-12)
        joints = msgs["/joint_states"]
        self.assertEqual(len(joints), STEPS)
        self.assertEqual(list(joints[0].name), urdf_wheel_joints())
        for o, j in zip(odom, joints):
            self.assertEqual(o.header.stamp, j.header.stamp)
            wl, wr = j.velocity
            self.assertAlmostEqual(o.twist.twist.linear.x, WHEEL_R * (wl + wr) / 2, delta=1e-12)
            self.assertAlmostEqual(o.twist.twist.angular.z, WHEEL_R * (wr - wl) / TRACK,
                                   delta=1e-12)
        self.check_diagnostics(msgs["/diagnostics"])
        return msgs

    def check_diagnostics(self, diags):
        """The plant's diagnostics in the bag: at t = 0, 1, ..., 11 s and at the end (11.5 s),
        its three statuses; commands applied, no physics error."""
        ours = [m for m in diags if m.status[0].name.startswith("lpv_tracker_plant:")]
        self.assertEqual(len(ours), 13)
        names = [s.name for s in ours[0].status]
        self.assertEqual(names, ["lpv_tracker_plant: cmd_vel", "lpv_tracker_plant: physics",
                                 "lpv_tracker_plant: clock"])
        self.assertEqual(ours[0].status[0].message, "waiting for cmd_vel")
        last = {s.name.split(": ")[1]: s for s in ours[-1].status}
        self.assertEqual((last["cmd_vel"].level, last["cmd_vel"].message),
                         (0, "commands applied"))
        values = {v.key: v.value for v in last["cmd_vel"].values}
        self.assertEqual(values["commands received"], str(STEPS))
        self.assertTrue(all(m.status[1].level < 2 for m in ours), "physics ERROR")
        clock = {v.key: v.value for v in last["clock"].values}
        self.assertEqual((clock["mode"], float(clock["simulated time [s]"])), ("lockstep", 11.5))

    def check_lpv_sim(self, bag, pose_source, name):
        """The run's tracking errors equal lpv_sim's with that pose source: rms within RTOL
        (tools/bag_metrics.py --compare), every step within E_TOL."""
        import csv

        if not LPV_SIM.exists():
            self.skipTest(f"{LPV_SIM} not built")
        out = WORK / f"lpv_sim_{name}"
        subprocess.run([str(LPV_SIM), "--scenario", str(SCENARIO), "--controller", "lpv",
                        "--pose-source", pose_source, "--out", str(out), "-q"], check=True)
        r = subprocess.run(
            [sys.executable, str(Path(ARGS.source) / "tools/bag_metrics.py"), str(bag),
             "--out", str(WORK / f"{name}_metrics.json"), "--compare",
             str(out / "metrics.json"), "--rtol", str(RTOL)],
            capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        sys.path.insert(0, str(Path(ARGS.source) / "tools"))
        import bag_metrics

        rows = bag_metrics.read_rows(str(bag), "/tracking_status", "/plant_truth")
        with open(out / "trace.csv") as f:
            trace = list(csv.DictReader(f))
        self.assertEqual(len(rows), len(trace))
        worst = max(abs(getattr(r, k) - float(t[k])) for r, t in zip(rows, trace)
                    for k in ("e1", "e2", "e3"))
        print(f"{name}: ROS vs lpv_sim --pose-source {pose_source}: max |e| difference "
              f"{worst:.2e}")
        self.assertLess(worst, E_TOL)

    def test_1_wheels_without_tf(self):
        rc, log, bag, watch = launch(
            "wheels", ["odom_source:=wheels", "publish_tf:=false"], own_tf=True)
        msgs = self.check_common(rc, log, bag)
        # /tf: the plant's messages (live and recorded) hold the wheels, never odom -> base_link
        with watch.lock:
            live = list(watch.plant_msgs)
        self.assertGreater(watch.owned, 0, "this test's broadcast was not seen")
        self.assertGreater(len(live), 0, "no /tf message of the plant seen")
        self.assertEqual(len(msgs["/tf"]), STEPS)
        recorded = [[(t.header.frame_id, t.child_frame_id) for t in m.transforms]
                    for m in msgs["/tf"]]
        for tfs in [[(p, c) for p, c, _, _ in m] for m in live] + recorded:
            self.assertEqual(tfs, [("base_link", "left_wheel"), ("base_link", "right_wheel")])

        odom, truth = msgs["/odom"], msgs["/ground_truth/odom"]
        z0 = odom[0].pose.pose.position.z
        self.assertTrue(all(m.pose.pose.position.z == z0 for m in odom), "planar: z constant")
        self.assertTrue(all(m.pose.pose.orientation.x == 0 and m.pose.pose.orientation.y == 0
                            for m in odom), "planar: no roll, no pitch")
        truth_z = max(m.pose.pose.position.z for m in truth) - truth[0].pose.pose.position.z
        self.assertAlmostEqual(truth_z, HUMP_HEIGHT, delta=0.01)  # the truth climbed the hump
        extra = xy_length(odom) - xy_length(truth)
        predicted = hump_extra(truth)
        drift = max(math.dist((o.pose.pose.position.x, o.pose.pose.position.y),
                              (g.pose.pose.position.x, g.pose.pose.position.y))
                    for o, g in zip(odom, truth))
        print(f"wheels: odometry travelled {extra * 1000:.1f} mm more than the truth (hump "
              f"predicts {predicted * 1000:.1f} mm); largest position error {drift:.3f} m")
        self.assertGreater(predicted, 0.01)
        self.assertAlmostEqual(extra, predicted, delta=EXTRA_TOL)
        self.assertLess(drift, MAX_DRIFT)
        self.check_lpv_sim(bag, "odometry", "wheels")

    def test_2_wheels_tilt_with_tf(self):
        rc, log, bag, _ = launch("wheels_tilt", ["odom_source:=wheels_tilt"], own_tf=False)
        msgs = self.check_common(rc, log, bag)
        odom, truth = msgs["/odom"], msgs["/ground_truth/odom"]
        self.assertEqual(len(msgs["/tf"]), STEPS)
        for o, m in zip(odom, msgs["/tf"]):
            t = m.transforms[0]
            self.assertEqual((t.header.frame_id, t.child_frame_id), ("odom", "base_link"))
            self.assertEqual(t.header.stamp, o.header.stamp)
            p, d = o.pose.pose.position, t.transform.translation
            self.assertEqual((d.x, d.y, d.z), (p.x, p.y, p.z))
            q, r = o.pose.pose.orientation, t.transform.rotation
            self.assertEqual((r.x, r.y, r.z, r.w), (q.x, q.y, q.z, q.w))
            self.assertEqual([x.child_frame_id for x in m.transforms[1:]],
                             ["left_wheel", "right_wheel"])
        # z: the odometry climbs the hump's height and comes back down (it leads the truth by
        # the caster's 0.33 m: the body pitches before the axle climbs, up to ~50 mm of z)
        def rise(msgs):
            return max(m.pose.pose.position.z for m in msgs) - msgs[0].pose.pose.position.z

        z_end = odom[-1].pose.pose.position.z - truth[-1].pose.pose.position.z
        d_err = xy_length(odom) - xy_length(truth)
        print(f"wheels_tilt: rose {rise(odom) * 1000:.1f} mm (truth {rise(truth) * 1000:.1f}), "
              f"z error at the end {z_end * 1000:+.1f} mm, travelled distance "
              f"{d_err * 1000:+.1f} mm vs the truth")
        self.assertAlmostEqual(rise(odom), rise(truth), delta=TILT_Z_TOL)
        self.assertLess(abs(z_end), TILT_Z_TOL)
        self.assertLess(abs(d_err), TILT_DISTANCE_TOL)
        self.check_lpv_sim(bag, "odometry-tilt", "wheels_tilt")


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        import rospy

        rospy.init_node("plant_odometry", anonymous=True, disable_signals=True)
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
