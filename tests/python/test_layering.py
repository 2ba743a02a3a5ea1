"""The layers of docs/architecture.md (its include table), enforced on the #include lines:

- the core (include/lpv_tracker/*.hpp) uses the standard library, Eigen and other core headers
  only: no io/, sim/, calibration/ or node/ header, and never ROS, ODE, yaml-cpp or Ceres;
- the declarations of the compiled parts (include/lpv_tracker/{io,sim,calibration,node}/) and the
  ROS-free node core (src/node/) include no ROS, ODE, yaml-cpp or Ceres header either (those stay
  in src/ and ros/).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
INCLUDE = REPO / "include/lpv_tracker"
INCLUDE_LINE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)
# Headers of the libraries a layer must not see (ROS 1, ODE, yaml-cpp, Ceres).
FOREIGN = re.compile(
    r"^(ros/|rosbag/|tf2|tf2_ros/|diagnostic_|nav_msgs/|sensor_msgs/|geometry_msgs/|std_msgs/"
    r"|lpv_tracker/(TrackingStatus|PlantTruth|RecordingSummary)\.h|ode/|yaml-cpp/|ceres/)"
)
COMPILED_PARTS = ("io", "sim", "calibration", "node")


def includes(path: Path):
    return INCLUDE_LINE.findall(path.read_text())


def core_headers():
    return sorted(INCLUDE.glob("*.hpp"))


def declaration_headers():
    return sorted(p for part in COMPILED_PARTS for p in (INCLUDE / part).glob("*.hpp"))


def test_the_scan_finds_the_headers():
    assert len(core_headers()) >= 15 and len(declaration_headers()) >= 15
    assert "Eigen/Core" in includes(INCLUDE / "types.hpp")  # the regular expression works


@pytest.mark.parametrize("header", core_headers(), ids=lambda p: p.name)
def test_core_header_includes_only_std_eigen_and_core(header):
    bad = []
    for inc in includes(header):
        if inc.startswith("lpv_tracker/"):
            rest = inc[len("lpv_tracker/") :]
            if "/" in rest:  # lpv_tracker/io/..., lpv_tracker/sim/... are not core
                bad.append(inc)
        elif not (inc.startswith("Eigen/") or "/" not in inc and "." not in inc):
            bad.append(inc)  # neither Eigen nor a standard header (<cmath>, <vector>...)
    assert not bad, f"{header.relative_to(REPO)} includes {bad}"


@pytest.mark.parametrize(
    "path",
    declaration_headers() + sorted((REPO / "src/node").glob("*.*pp")),
    ids=lambda p: str(p.relative_to(REPO)),
)
def test_no_ros_ode_yaml_or_ceres_outside_src_and_ros(path):
    bad = [inc for inc in includes(path) if FOREIGN.match(inc)]
    assert not bad, f"{path.relative_to(REPO)} includes {bad}"


def test_a_foreign_include_would_be_caught():
    assert FOREIGN.match("ros/ros.h") and FOREIGN.match("yaml-cpp/yaml.h")
    assert FOREIGN.match("ode/ode.h") and FOREIGN.match("ceres/ceres.h")
    assert not FOREIGN.match("Eigen/Core") and not FOREIGN.match("lpv_tracker/types.hpp")
