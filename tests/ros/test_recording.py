#!/usr/bin/env python3
"""Lossless recording (sim.launch record:=true: the plant writes the bag inside the lockstep
handshake, ros/src/run_recorder.hpp), against a real master:

- the plant and then the controller are frozen (SIGSTOP) for a second each in the middle of a
  lockstep run: the run waits for them, and the bag still holds every message of every topic;
- a message dropped from that bag, or its summary missing, makes tools/bag_metrics.py fail
  (exit 2) naming the topic and how many are missing;
- `rosbag record -a` beside the same kind of run, frozen for a second: bag_metrics --expect
  (the plant's stats_file) reports exactly what that bag lacks, and fails if anything is;
- a tracking_status lost on its way to the plant (a controller that skips a step number) fails
  the run (exit 6) with an ERROR naming it, and leaves no bag; an unwritable ~bag stops the
  plant at start-up naming the file."""

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest
import xmlrpc.client
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SOURCE = Path(ARGS.source).resolve()
LAUNCH = str(SOURCE / "ros/launch/sim.launch")
BAG_METRICS = str(SOURCE / "tools/bag_metrics.py")
SCENARIO = str(SOURCE / "config/scenarios/paper_ramps.yaml")
DURATION = 47.0  # [s]: all of paper_ramps (4700 steps: 2-4 s of wall time in lockstep)
STEPS = 4700
STALL = 1.0  # [s] each node is frozen this long
# plant_truth messages seen by this test before it freezes the plant, then the controller: early,
# so that this test's (Python) subscriber may lag far behind the run and still freeze it mid-run
STALL_AT = (400, 800)
SUMMARY = "/lpv_tracker/recording"


def node_pid(name):
    """PID of a ROS node, through the master and the node's own XML-RPC API."""
    master = xmlrpc.client.ServerProxy(ENV["ROS_MASTER_URI"])
    code, msg, uri = master.lookupNode("/test_recording", name)
    if code != 1:
        raise RuntimeError(f"{name}: {msg}")
    code, msg, pid = xmlrpc.client.ServerProxy(uri).getPid("/test_recording")
    return pid


def bag_metrics(*args):
    return subprocess.run([sys.executable, BAG_METRICS, *map(str, args)], capture_output=True,
                          text=True)


def launch(name, *extra):
    """sim.launch in lockstep on paper_ramps for DURATION, recording WORK/name.bag."""
    bag, stats = WORK / f"{name}.bag", WORK / f"{name}.json"
    for f in (bag, stats):
        if f.exists():
            f.unlink()
    cmd = ["roslaunch", "-p", str(PORT), LAUNCH, f"scenario:={SCENARIO}", "mode:=lockstep",
           f"duration:={DURATION}", "record:=true", f"bag:={bag}", f"stats_file:={stats}",
           "start_delay:=1.0", *extra]  # start_delay: this test's subscriber connects first
    return ros_harness.spawn(cmd, ENV, WORK / f"{name}.log"), bag, stats


class TruthCounter:
    """Counts plant_truth messages; calls `at[n]` (in the callback thread) at the n-th."""

    def __init__(self, at):
        import rospy
        from lpv_tracker.msg import PlantTruth

        self.n = 0
        self.at = dict(at)
        self.errors = []  # raised by the actions (rospy would only log them)
        self.sub = rospy.Subscriber("plant_truth", PlantTruth, self.on_truth, queue_size=None)

    def on_truth(self, _):
        self.n += 1
        action = self.at.pop(self.n, None)
        if action:
            try:
                action()
            except Exception as e:  # noqa: BLE001 -- reported by the test
                self.errors.append(repr(e))


def freeze(name, seconds, done):
    """SIGSTOP the node, SIGCONT it `seconds` later (in another thread)."""
    pid = node_pid(name)
    os.kill(pid, signal.SIGSTOP)

    def thaw():
        time.sleep(seconds)
        os.kill(pid, signal.SIGCONT)
        done.set()

    threading.Thread(target=thaw, daemon=True).start()


class A_StalledNodes(unittest.TestCase):
    """The plant (the recorder) and the controller each frozen for STALL in mid-run."""

    @classmethod
    def setUpClass(cls):
        cls.thawed = [threading.Event(), threading.Event()]
        counter = TruthCounter({
            STALL_AT[0]: lambda: freeze("/lpv_tracker_plant", STALL, cls.thawed[0]),
            STALL_AT[1]: lambda: freeze("/lpv_tracker_controller", STALL, cls.thawed[1]),
        })
        proc, cls.bag, cls.stats = launch("stalled")
        try:
            cls.rc = proc.wait(timeout=90)
        except subprocess.TimeoutExpired:
            cls.rc = None
        finally:
            ros_harness.stop(proc)
            counter.sub.unregister()
        cls.errors = counter.errors
        cls.log = (WORK / "stalled.log").read_text()

    def test_01_run_ends_and_both_nodes_were_frozen(self):
        self.assertEqual(self.rc, 0, self.log[-3000:])
        self.assertTrue(all(e.is_set() for e in self.thawed),
                        f"a node was not frozen: {self.errors}\n{self.log[-3000:]}")
        self.assertTrue(self.bag.exists(), self.log[-3000:])
        stats = json.loads(self.stats.read_text())
        self.assertEqual(stats["steps"], STEPS)
        self.assertGreater(stats["wall_time_s"], 2 * STALL)  # the run waited for both
        print(f"stalled run: {stats['wall_time_s']:.2f} s wall for {STEPS} steps")

    def test_02_bag_has_every_message(self):
        import rosbag

        r = bag_metrics(self.bag)
        self.assertEqual(r.returncode, 0, r.stderr)
        with rosbag.Bag(str(self.bag)) as bag:
            counts = {t: i.message_count for t, i in bag.get_type_and_topic_info().topics.items()}
        for topic in ("/odom", "/tf", "/joint_states", "/plant_truth", "/clock", "/cmd_vel",
                      "/tracking_status"):
            self.assertEqual(counts.get(topic), STEPS, f"{topic}: {counts}")
        self.assertEqual(counts.get("/imu/data_raw"), STEPS - 1)  # the first at t = 0.01 s
        self.assertEqual(counts.get(SUMMARY), 1)
        stats = json.loads(self.stats.read_text())
        self.assertEqual(stats["recorded"], {t: n for t, n in counts.items() if t != SUMMARY})

    def test_03_a_dropped_message_fails_the_check(self):
        import rosbag

        cut = WORK / "cut.bag"
        nosummary = WORK / "nosummary.bag"
        with rosbag.Bag(str(self.bag)) as src, rosbag.Bag(str(cut), "w") as a, \
                rosbag.Bag(str(nosummary), "w") as b:
            k = 0
            for topic, msg, t, conn in src.read_messages(raw=True, return_connection_header=True):
                if topic == "/cmd_vel":
                    k += 1
                if not (topic == "/cmd_vel" and k == 1000):
                    a.write(topic, msg, t, raw=True, connection_header=conn)
                if topic != SUMMARY:
                    b.write(topic, msg, t, raw=True, connection_header=conn)
        r = bag_metrics(cut)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn(f"/cmd_vel: {STEPS - 1} messages, the run produced {STEPS} (1 lost)",
                      r.stderr)
        r = bag_metrics(nosummary)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn(f"no {SUMMARY} summary", r.stderr)


class B_RosbagRecordBeside(unittest.TestCase):
    """`rosbag record -a` (fixed 100-message subscriber queues) beside a recorded run, frozen
    for STALL: the check against the plant's counts names exactly what it lost."""

    def test_check_reports_what_rosbag_record_lost(self):
        import rosbag

        ext = WORK / "rosbag_record.bag"
        if ext.exists():
            ext.unlink()
        rec = ros_harness.spawn(["rosbag", "record", "-a", "-O", str(ext), "__name:=ext_recorder"],
                                ENV, WORK / "rosbag_record.log")
        thawed = threading.Event()
        counter = TruthCounter({STALL_AT[0]: lambda: freeze("/ext_recorder", STALL, thawed)})
        proc, bag, stats = launch("beside")
        try:
            self.assertEqual(proc.wait(timeout=90), 0)
        finally:
            ros_harness.stop(proc)
            counter.sub.unregister()
        thawed.wait(timeout=10)
        time.sleep(1.0)  # let it write what it still has
        ros_harness.stop(rec)
        self.assertTrue(thawed.is_set(), f"rosbag record was not frozen: {counter.errors}")
        self.assertEqual(bag_metrics(bag).returncode, 0)  # the plant's own bag is complete
        expected = json.loads(stats.read_text())["recorded"]
        with rosbag.Bag(str(ext)) as b:
            got = {t: i.message_count for t, i in b.get_type_and_topic_info().topics.items()}
        lost = {t: n - got.get(t, 0) for t, n in expected.items() if got.get(t, 0) < n}
        r = bag_metrics(ext, "--expect", stats)
        print(f"rosbag record, frozen {STALL} s: lost {lost or 'nothing'}")
        for topic, n in lost.items():
            self.assertIn(f"{topic}: {expected[topic] - n} messages, the run produced "
                          f"{expected[topic]} ({n} lost)", r.stderr)
        self.assertEqual(r.returncode, 2 if lost else 0, r.stderr)


class C_LostStatus(unittest.TestCase):
    """A controller (this test) that answers every odometry message but skips one
    tracking_status step number: the plant must fail the recording instead of writing it."""

    def run_plant(self, name, bag, duration=1.0):
        import rospy

        rospy.set_param("/use_sim_time", False)  # a previous sim.launch set it
        devel = Path(ARGS.devel) / "lib/lpv_tracker"
        return ros_harness.spawn(
            [str(devel / "lpv_tracker_plant"), f"_scenario:={SCENARIO}", "_mode:=lockstep",
             f"_duration:={duration}", f"_bag:={bag}", "_lockstep_timeout:=20"],
            ENV, WORK / f"{name}.log")

    def test_01_gap_in_steps_fails_the_run(self):
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist
        from lpv_tracker.msg import PlantTruth, TrackingStatus
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu

        cmd = rospy.Publisher("cmd_vel", Twist, queue_size=100, tcp_nodelay=True)
        status = rospy.Publisher("tracking_status", TrackingStatus, queue_size=100,
                                 tcp_nodelay=True)
        diag = rospy.Publisher("diagnostics", DiagnosticArray, queue_size=10)
        steps = [0]

        def on_odom(m):
            steps[0] += 1
            cmd.publish(Twist())
            s = TrackingStatus()
            s.header.stamp = m.header.stamp
            s.step = steps[0] + (1 if steps[0] >= 50 else 0)  # step 50 never arrives
            status.publish(s)

        subs = [rospy.Subscriber("odom", Odometry, on_odom, queue_size=None, tcp_nodelay=True),
                rospy.Subscriber("imu/data_raw", Imu, lambda _: None),
                rospy.Subscriber("plant_truth", PlantTruth, lambda _: None)]
        bag = WORK / "gap.bag"
        try:
            plant = self.run_plant("gap", bag)
            rc = plant.wait(timeout=60)
        finally:
            for x in subs + [cmd, status, diag]:
                x.unregister()
        log = (WORK / "gap.log").read_text()
        self.assertEqual(rc, 6, log[-2000:])
        self.assertIn("tracking_status: 1 lost", log)
        self.assertFalse(bag.exists())
        self.assertFalse(Path(str(bag) + ".partial").exists())

    def test_02_unwritable_bag_stops_at_start(self):
        bag = WORK / "no_such_dir" / "x.bag"
        plant = self.run_plant("unwritable", bag)
        rc = plant.wait(timeout=30)
        log = (WORK / "unwritable.log").read_text()
        self.assertEqual(rc, 2, log[-2000:])
        self.assertIn(f"{bag}.partial: cannot write the bag", log)


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    shutil.rmtree(WORK / "ros_home", ignore_errors=True)
    with ros_harness.roscore(ENV, PORT, WORK):
        import rospy

        rospy.init_node("test_recording", disable_signals=True)
        result = unittest.main(argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2,
                               warnings="ignore", exit=False)
    sys.exit(0 if result.result.wasSuccessful() else 1)
