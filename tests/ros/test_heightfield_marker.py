#!/usr/bin/env python3
"""The plant's latched terrain_heightfield marker (docs/ros.md, topics): with
heightfield_test.yaml (a 9 x 7 grid of 0.1 m cells from config/terrain/test_bump.pgm, a 5 cm
bump) one TRIANGLE_LIST marker in the odom frame holding the grid's 2 x 8 x 6 triangles, whose
corners are the grid's samples (x 0.6..1.4, y -0.3..0.3, z 0..0.05 m); with a scenario without
a heightfield (short_test.yaml) the topic is not advertised. The plant runs alone in real time
for 2 s; the marker is latched (a late subscriber such as rviz gets it too) and sent once."""

import sys
import threading
import time
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_harness  # noqa: E402

ARGS, ENV, PORT, WORK = ros_harness.setup(sys.argv[1:] if __name__ == "__main__" else [])
SCENARIOS = Path(ARGS.source) / "config/scenarios"
PLANT = Path(ARGS.devel) / "lib/lpv_tracker/lpv_tracker_plant"
NODE_TIMEOUT = 30.0  # [s]


class HeightfieldMarker(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospy

        rospy.init_node("heightfield_marker", anonymous=True, disable_signals=True)

    def run_plant(self, name, scenario):
        """The plant on `scenario` for 2 s of real time; (the MarkerArray messages received
        while it ran, the master's published topics once all of the plant's were up, its log)."""
        import rospy
        from visualization_msgs.msg import MarkerArray

        got, lock = [], threading.Lock()

        def on_msg(m):
            with lock:
                got.append(m)

        sub = rospy.Subscriber("terrain_heightfield", MarkerArray, on_msg, queue_size=None)
        log = WORK / f"{name}.log"
        for k, v in {"mode": "realtime", "duration": 2.0, "end_delay": 0}.items():
            rospy.set_param(f"/{name}/{k}", v)
        proc = ros_harness.spawn(
            [str(PLANT), f"__name:={name}", f"_scenario:={scenario}"], ENV, log
        )
        topics = []
        try:
            deadline = time.time() + NODE_TIMEOUT
            while time.time() < deadline and proc.poll() is None:
                topics = [t for t, _ in rospy.get_published_topics()]
                # diagnostics is advertised last, once every other topic is (run() after the
                # constructor): a list taken before it may miss terrain_heightfield
                if "/diagnostics" in topics and (got or "/terrain_heightfield" not in topics):
                    break
                time.sleep(0.05)
            time.sleep(0.5)  # a second message would be a bug: give it the time to come
            rc = proc.wait(timeout=NODE_TIMEOUT)
        finally:
            ros_harness.stop(proc)
            sub.unregister()
        self.assertEqual(rc, 0, log.read_text()[-2000:])
        return got, topics, log.read_text()

    def test_the_heightfield_is_one_triangle_list(self):
        from visualization_msgs.msg import Marker

        got, topics, log = self.run_plant("with_heightfield", SCENARIOS / "heightfield_test.yaml")
        self.assertIn("/terrain_heightfield", topics)
        self.assertEqual(len(got), 1, log[-2000:])
        self.assertEqual(len(got[0].markers), 1)
        m = got[0].markers[0]
        self.assertEqual(m.type, Marker.TRIANGLE_LIST)
        self.assertEqual(m.header.frame_id, "odom")
        self.assertEqual(m.ns, "heightfield")
        self.assertEqual(len(m.points), 3 * 2 * 8 * 6)
        self.assertEqual(len(m.colors), len(m.points))
        xs = sorted({round(p.x, 9) for p in m.points})
        ys = sorted({round(p.y, 9) for p in m.points})
        self.assertEqual(xs, [round(0.6 + 0.1 * c, 9) for c in range(9)])
        self.assertEqual(ys, [round(-0.3 + 0.1 * r, 9) for r in range(7)])
        levels = [0, 0, 4, 8, 10, 8, 4, 0, 0]  # test_bump.pgm's rows, times 0.005 m
        for p in m.points:
            c = round((p.x - 0.6) / 0.1)
            self.assertAlmostEqual(p.z, 0.005 * levels[c], delta=1e-12)
        # each triangle faces up (counter-clockwise seen from above)
        for i in range(0, len(m.points), 3):
            a, b, c = m.points[i : i + 3]
            self.assertGreater((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0.0)

    def test_no_heightfield_no_topic(self):
        got, topics, log = self.run_plant("without_heightfield", SCENARIOS / "short_test.yaml")
        self.assertIn("/odom", topics, log[-2000:])  # the node was up
        self.assertNotIn("/terrain_heightfield", topics)
        self.assertEqual(got, [])


if __name__ == "__main__":
    ros_harness.use_env_here(ENV)
    with ros_harness.roscore(ENV, PORT, WORK):
        result = unittest.main(
            argv=[sys.argv[0]] + ARGS.unittest_args, verbosity=2, warnings="ignore", exit=False
        )
    sys.exit(0 if result.result.wasSuccessful() else 1)
