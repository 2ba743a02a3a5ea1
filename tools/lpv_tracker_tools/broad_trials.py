"""BROAD trials (Laidig et al., Data 6(7), 2021, doi:10.3390/data6070072, CC-BY-4.0) read and
converted to this project's conventions, for lpv-broad-eval.

A trial comes either from the dataset's Matlab files, DATASET/data_mat/NN_name.mat (read with
scipy.io.loadmat: imu_acc [m/s^2], imu_gyr [rad/s], opt_quat (sensor to ENU, w x y z),
movement, sampling_rate [Hz]), or from an excerpt CSV DATASET/NN_name.csv with the header
``t,ax,ay,az,gx,gy,gz,qw,qx,qy,qz,movement`` (docs/outputs.md; tests/data/broad/ ships one).

Frames: the BROAD IMU reports specific force (at rest +g along the axis that points up) and a
right-handed rate, and its optical reference is the orientation of the same sensor frame in ENU.
That is our IMU convention (docs/design.md section 2: FLU, specific force, (0, 0, +g) level at
rest), so the sensor frame is taken as the IMU frame unchanged: `to_imu_frame` keeps the axes
and `rest_vertical_mismatch_deg` checks the claim on the data (the accelerometer at rest must
point along the reference's vertical).
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np

from . import bounded_file
from .cli import file_error
from .inclination_metric import earth_error_quaternion, inclination_error, quat_from_vertical

#: Largest trial file read [bytes] (a BROAD .mat is about 4 MB).
MAX_TRIAL_BYTES = 256 << 20
EXCERPT_COLUMNS = ("t", "ax", "ay", "az", "gx", "gy", "gz", "qw", "qx", "qy", "qz", "movement")


@dataclasses.dataclass
class Trial:
    name: str  # e.g. "07_undisturbed_fast_rotation_B"
    rate: float  # [Hz]
    acc: np.ndarray  # (N, 3) specific force in the IMU frame [m/s^2]
    gyr: np.ndarray  # (N, 3) angular rate in the IMU frame [rad/s]
    quat: np.ndarray  # (N, 4) optical reference, IMU frame to ENU (w, x, y, z); NaN rows: lost
    movement: np.ndarray  # (N,) bool: the samples the error is taken over
    source: str = ""

    @property
    def dt(self) -> float:
        return 1.0 / self.rate

    @property
    def time(self) -> np.ndarray:
        return np.arange(len(self.acc)) * self.dt


def trial_class(name: str) -> str:
    """The class of a trial from its name: "07_undisturbed_fast_rotation_B" -> "undisturbed
    fast rotation" (the number and the repetition letter dropped)."""
    stem = re.sub(r"^\d+_", "", name)
    stem = re.sub(r"_[A-Z]$", "", stem)
    return stem.replace("_", " ")


def to_imu_frame(acc: np.ndarray, gyr: np.ndarray) -> tuple:
    """The BROAD sensor's accelerometer and gyro samples in our IMU frame (module docstring:
    the same axes, specific force), as float arrays (N, 3)."""
    acc, gyr = np.asarray(acc, float), np.asarray(gyr, float)
    return acc.copy(), gyr.copy()


def _check_shapes(path, acc, gyr, quat, movement, rate) -> None:
    n = len(acc)
    if n < 3:
        raise file_error(path, f"{n} samples: too short")
    for key, arr, cols in (("imu_acc", acc, 3), ("imu_gyr", gyr, 3), ("opt_quat", quat, 4)):
        if arr.shape != (n, cols):
            raise file_error(path, f"{key}: shape {arr.shape}, expected ({n}, {cols})")
        if key != "opt_quat" and not np.all(np.isfinite(arr)):
            row = int(np.argwhere(~np.isfinite(arr))[0][0])
            raise file_error(path, f"{key}: sample {row + 1} is not finite")
    if movement.shape != (n,):
        raise file_error(path, f"movement: shape {movement.shape}, expected ({n},)")
    if not (np.isfinite(rate) and 1.0 <= rate <= 1e5):
        raise file_error(path, f"sampling_rate: {rate} Hz is not in [1, 1e5]")


def load_mat(path: Path) -> Trial:
    """A trial from a BROAD .mat file (module docstring)."""
    import io

    import scipy.io

    data = bounded_file.read_bytes(path, MAX_TRIAL_BYTES)
    try:
        d = scipy.io.loadmat(io.BytesIO(data), squeeze_me=True)
    except Exception as exc:  # scipy raises several kinds for a damaged file
        raise file_error(path, f"not a readable Matlab file: {exc}") from None
    missing = [
        k for k in ("imu_acc", "imu_gyr", "opt_quat", "movement", "sampling_rate") if k not in d
    ]
    if missing:
        raise file_error(path, f"missing {', '.join(missing)} (not a BROAD trial?)")
    acc, gyr = to_imu_frame(d["imu_acc"], d["imu_gyr"])
    quat = np.asarray(d["opt_quat"], float)
    movement = np.asarray(d["movement"]).astype(bool)
    rate = float(d["sampling_rate"])
    _check_shapes(path, acc, gyr, quat, movement, rate)
    return Trial(Path(path).stem, rate, acc, gyr, quat, movement, str(path))


def load_excerpt(path: Path) -> Trial:
    """A trial from an excerpt CSV (module docstring); the rate from its time stamps."""
    text = bounded_file.read_text(path, MAX_TRIAL_BYTES)
    lines = text.splitlines()
    if not lines or tuple(c.strip() for c in lines[0].split(",")) != EXCERPT_COLUMNS:
        raise file_error(path, f"line 1: expected the header {','.join(EXCERPT_COLUMNS)}")
    rows = []
    for lineno, line in enumerate(lines[1:], start=2):
        fields = line.split(",")
        if len(fields) != len(EXCERPT_COLUMNS):
            raise file_error(
                path, f"line {lineno}: {len(fields)} columns, expected {len(EXCERPT_COLUMNS)}"
            )
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            bad = next(c for c, f in zip(EXCERPT_COLUMNS, fields) if not _is_number(f))
            raise file_error(path, f"line {lineno}: column {bad}: not a number") from None
    a = np.array(rows, float).reshape(-1, len(EXCERPT_COLUMNS))
    if len(a) < 3:
        raise file_error(path, f"{len(a)} samples: too short")
    steps = np.diff(a[:, 0])
    period = float(np.median(steps))
    bad = np.flatnonzero(~(np.abs(steps - period) <= 0.01 * period))
    if bad.size or not period > 0:
        line = int(bad[0]) + 3 if bad.size else 3
        raise file_error(path, f"line {line}: column t: irregular or non-increasing time stamp")
    acc, gyr = to_imu_frame(a[:, 1:4], a[:, 4:7])
    movement = a[:, 11]
    if not np.all((movement == 0) | (movement == 1)):
        raise file_error(path, "column movement: values other than 0 and 1")
    _check_shapes(path, acc, gyr, a[:, 7:11], movement, 1.0 / period)
    return Trial(Path(path).stem, 1.0 / period, acc, gyr, a[:, 7:11], movement == 1, str(path))


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def find_trials(dataset: Path) -> list:
    """The trial files of `dataset`: DATASET/data_mat/*.mat (a BROAD copy), else DATASET/*.csv
    (excerpts), sorted by name."""
    dataset = Path(dataset)
    if not dataset.is_dir():
        raise file_error(dataset, "not a directory (the BROAD dataset or a directory of excerpts)")
    mats = sorted((dataset / "data_mat").glob("*.mat"))
    if mats:
        return mats
    csvs = sorted(dataset.glob("*.csv"))
    if csvs:
        return csvs
    raise file_error(dataset, "holds no data_mat/*.mat and no *.csv trial")


def load_trial(path: Path) -> Trial:
    return load_mat(path) if Path(path).suffix == ".mat" else load_excerpt(path)


def rest_vertical_mismatch_deg(trial: Trial, window: int = 200) -> float:
    """Mean angle [deg] between the accelerometer's vertical and the optical reference's over
    the first `window` samples with a reference outside the movement phases (at rest). Small
    (a degree or two) when the frames agree; near 180 deg if the specific-force sign were
    wrong. NaN when the trial has no such samples."""
    rest = np.flatnonzero(~trial.movement & np.isfinite(trial.quat[:, 0]))[:window]
    if rest.size == 0:
        return float("nan")
    err = inclination_error(
        earth_error_quaternion(quat_from_vertical(trial.acc[rest]), trial.quat[rest])
    )
    return float(np.rad2deg(np.mean(err)))


def write_imu_csv(trial: Trial, path: Path) -> None:
    """The trial as imu.csv (docs/outputs.md: t, ax, ay, az, gx, gy, gz), t = k / rate [s]."""
    from .atomic_file import atomic_output

    data = np.column_stack([trial.time, trial.acc, trial.gyr])
    with atomic_output(path) as f:
        f.write("t,ax,ay,az,gx,gy,gz\n")
        np.savetxt(f, data, fmt="%.9g", delimiter=",")


def write_excerpt(trial: Trial, start_s: float, seconds: float, path: Path) -> Trial:
    """Samples [start_s, start_s + seconds) of `trial` as an excerpt CSV (module docstring),
    rounded to what the sensor resolves (acc 1e-4 m/s^2, rate 1e-5 rad/s, quaternion 1e-6)."""
    from .atomic_file import atomic_output

    k0 = int(round(start_s * trial.rate))
    k1 = min(len(trial.acc), k0 + int(round(seconds * trial.rate)))
    if not 0 <= k0 < k1:
        raise file_error(trial.source, f"no samples in [{start_s}, {start_s + seconds}) s")
    with atomic_output(path) as f:
        f.write(",".join(EXCERPT_COLUMNS) + "\n")
        for k in range(k0, k1):
            t = (k - k0) / trial.rate
            a, g, q = trial.acc[k], trial.gyr[k], trial.quat[k]
            f.write(
                f"{t:.6f},{a[0]:.4f},{a[1]:.4f},{a[2]:.4f},{g[0]:.5f},{g[1]:.5f},{g[2]:.5f},"
                f"{q[0]:.6f},{q[1]:.6f},{q[2]:.6f},{q[3]:.6f},{int(trial.movement[k])}\n"
            )
    return load_excerpt(path)
