"""tools/bag_to_imu_csv.py on synthetic bags: the rows, the errors, lpv_calibrate reading them."""

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

rosbag = pytest.importorskip("rosbag")  # Debian's python3-rosbag (the venv sees system packages)
import rospy  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402
from std_msgs.msg import String  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "bag_to_imu_csv.py"
LPV_CALIBRATE = Path(os.environ.get("LPV_SIM", ROOT / "build/src/apps/lpv_sim")).parent / (
    "lpv_calibrate"
)
G = 9.81


def imu_message(t: float, theta: float) -> Imu:
    """Specific force of a robot at rest nose up by theta (docs/design.md section 2), zero rates."""
    m = Imu()
    m.header.stamp = rospy.Time.from_sec(t)
    m.linear_acceleration.x = G * math.sin(theta)
    m.linear_acceleration.z = G * math.cos(theta)
    m.angular_velocity.y = 0.001 * t
    return m


def write_bag(path: Path, n: int, topic: str = "/imu/data_raw") -> None:
    with rosbag.Bag(str(path), "w") as bag:
        for k in range(n):
            t = 100.0 + 0.01 * k
            bag.write(topic, imu_message(t, 0.2), rospy.Time.from_sec(t))
        bag.write("/chatter", String(data="x"), rospy.Time.from_sec(100.0))


def run(*args):
    return subprocess.run(
        [sys.executable, str(TOOL), *map(str, args)], capture_output=True, text=True
    )


def test_rows_are_the_messages(tmp_path):
    write_bag(tmp_path / "a.bag", 50)
    r = run(tmp_path / "a.bag", "--out", tmp_path / "imu.csv")
    assert r.returncode == 0, r.stderr
    lines = (tmp_path / "imu.csv").read_text().splitlines()
    assert lines[0] == "t,ax,ay,az,gx,gy,gz"
    assert len(lines) == 51
    assert lines[10].split(",")[0] == "0.090000000"  # relative to the first stamp (100 s)
    t, ax, ay, az, gx, gy, gz = map(float, lines[10].split(","))
    assert ax == pytest.approx(G * math.sin(0.2), rel=1e-8)
    assert az == pytest.approx(G * math.cos(0.2), rel=1e-8)
    assert gy == pytest.approx(0.001 * 100.09, rel=1e-6)
    assert ay == gx == gz == 0.0
    assert not list(tmp_path.glob(".imu.*")), "temporary file left behind"


def test_missing_topic_names_the_topics_there(tmp_path):
    write_bag(tmp_path / "a.bag", 5, topic="/other_imu")
    r = run(tmp_path / "a.bag", "--out", tmp_path / "imu.csv")
    assert r.returncode == 3
    assert "imu/data_raw" in r.stderr and "/other_imu" in r.stderr
    assert not (tmp_path / "imu.csv").exists()


def test_wrong_message_type_and_unreadable_bag(tmp_path):
    write_bag(tmp_path / "a.bag", 5)
    r = run(tmp_path / "a.bag", "--out", tmp_path / "imu.csv", "--topic", "chatter")
    assert r.returncode == 3 and "std_msgs/String" in r.stderr
    (tmp_path / "bad.bag").write_text("not a bag")
    r = run(tmp_path / "bad.bag", "--out", tmp_path / "imu.csv")
    assert r.returncode == 2 and "bad.bag" in r.stderr


def write_resting_bag(
    path: Path,
    t0_ns: int,
    sigma_a: float,
    sigma_g: float,
    bias_flu: float,
    seed: int = 4,
    n: int = 6000,
) -> None:
    """n samples at 100 Hz from t0_ns [ns] of a resting IMU tilted by 0.2 rad with white
    accelerometer noise (sigma_a), white gyro noise (sigma_g) and a pitch-axis gyro bias that
    random-walks as the filter's model says (eq. 25 with q = 2 sigma_g^2: per step sqrt(q Ts))."""
    import numpy as np

    rng = np.random.default_rng(seed)
    ts = 0.01
    walk = math.sqrt(2 * sigma_g**2 * ts)  # bias step std [rad/s]
    bias = bias_flu
    with rosbag.Bag(str(path), "w") as bag:
        for k in range(n):
            t_ns = t0_ns + k * 10_000_000
            stamp = rospy.Time(t_ns // 1_000_000_000, t_ns % 1_000_000_000)
            m = imu_message(0.0, 0.2)
            m.header.stamp = stamp
            m.linear_acceleration.x += rng.normal(0, sigma_a)
            m.linear_acceleration.y += rng.normal(0, sigma_a)
            m.linear_acceleration.z += rng.normal(0, sigma_a)
            m.angular_velocity.y = bias + rng.normal(0, sigma_g)
            bias += rng.normal(0, walk)
            bag.write("/imu/data_raw", m, stamp)


def calibrate(tmp_path: Path) -> str:
    """lpv_calibrate on tmp_path/imu.csv: the text of the calibration file it writes."""
    r = subprocess.run(
        [
            str(LPV_CALIBRATE),
            "--imu",
            str(tmp_path / "imu.csv"),
            "--out",
            str(tmp_path / "cal.yaml"),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    return (tmp_path / "cal.yaml").read_text()


@pytest.mark.skipif(not LPV_CALIBRATE.exists(), reason=f"{LPV_CALIBRATE} not built")
def test_lpv_calibrate_estimates_r_from_a_converted_bag(tmp_path):
    """60 s of a resting IMU (write_resting_bag) through a bag: lpv_calibrate's R is the
    accelerometer-pitch variance (sigma_a / g)^2 within 15 % and its initial bias lies within 3
    of its own standard errors of the truth (the walk blurs the initial value: about 0.003 rad/s
    here)."""
    import yaml

    sigma_a, sigma_g, bias_flu = 0.15, 0.002, -0.01
    write_resting_bag(tmp_path / "a.bag", 100_000_000_000, sigma_a, sigma_g, bias_flu)
    assert run(tmp_path / "a.bag", "--out", tmp_path / "imu.csv").returncode == 0
    text = calibrate(tmp_path)
    kalman = yaml.safe_load(text)["kalman"]
    r_true = (sigma_a / G) ** 2
    r_est, bias_est = float(kalman["r"]), float(kalman["initial_bias"])
    bias_se = float(yaml.safe_load(text)["standard_errors"]["initial_bias"])
    assert r_est == pytest.approx(r_true, rel=0.15), text
    assert abs(bias_est - (-bias_flu)) < 3 * bias_se, text  # paper sign = -FLU y


@pytest.mark.skipif(not LPV_CALIBRATE.exists(), reason=f"{LPV_CALIBRATE} not built")
def test_wall_clock_stamps_keep_their_sub_second_part(tmp_path):
    """A real robot's bag: header stamps on the wall clock (1.7e9 s, where a double printed in 9
    digits has a resolution of 10 s). The rows are relative to the first stamp, exact to the
    nanosecond, and lpv_calibrate recovers R = (sigma_a / g)^2 within 15 %."""
    import yaml

    sigma_a = 0.2
    t0_ns = 1_700_000_000_123_456_789
    write_resting_bag(tmp_path / "a.bag", t0_ns, sigma_a, 0.002, 0.004, seed=11)
    r = run(tmp_path / "a.bag", "--out", tmp_path / "imu.csv")
    assert r.returncode == 0, r.stderr
    r_est = float(yaml.safe_load(calibrate(tmp_path))["kalman"]["r"])
    assert r_est == pytest.approx((sigma_a / G) ** 2, rel=0.15)
    assert "1700000000.123456789" in r.stdout  # the first stamp, for the record
    lines = (tmp_path / "imu.csv").read_text().splitlines()
    assert [line.split(",")[0] for line in lines[1:4]] == [
        "0.000000000",
        "0.010000000",
        "0.020000000",
    ]
    assert lines[-1].split(",")[0] == "59.990000000"
