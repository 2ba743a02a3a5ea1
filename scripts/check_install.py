#!/usr/bin/python3
"""The Debian packages lpv_tracker needs, and a check that they are installed.

TABLE below is the one list: scripts/setup.sh installs `check_install.py --packages` (plus
`--rviz` with LPV_WITH_RVIZ=1) and runs `check_install.py` when it is done, so that a missing
package stops the quick start with its name instead of a test dying on an import.

    /usr/bin/python3 scripts/check_install.py            check; exit 1 naming what is missing
    /usr/bin/python3 scripts/check_install.py --rviz     also the rviz set (LPV_WITH_RVIZ=1 too)
    /usr/bin/python3 scripts/check_install.py --packages [--rviz]   the package names, one a line

Each entry is probed as the repository uses it: a Python module is imported by Debian's
interpreter (--python, default /usr/bin/python3: rospy and the message modules are not visible
to a pyenv one), a command is looked up in /usr/bin and /bin, a file (a glob) must exist, and
a "package" entry (a meta package or one with no single file to probe) must be installed in
dpkg. The Python packages of tools/requirements.txt are not here: they go into the venv by pip.
tests/python/test_check_install.py checks this table against setup.sh and the repository's
imports, launch files and subprocess calls.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import shutil
import subprocess
import sys
from typing import List, NamedTuple, Optional, Sequence


class Entry(NamedTuple):
    group: str  # "base" (always), "rviz" (LPV_WITH_RVIZ=1)
    kind: str  # "module", "command", "file" (a glob), "package"
    probe: str  # module name, command name, path glob, or the package name itself
    package: str  # the Debian package that provides it
    used_by: str


B, R = "base", "rviz"
# fmt: off
TABLE: List[Entry] = [
    # -- C++ toolchain and build tools
    Entry(B, "package", "build-essential", "build-essential", "every C++ build (g++, make)"),
    Entry(B, "command", "cmake", "cmake", "scripts/setup.sh, sanitize.sh, fuzz.sh (cmake, ctest)"),
    Entry(B, "command", "ctest", "cmake", "scripts/test.sh, scripts/sanitize.sh"),
    Entry(B, "command", "ninja", "ninja-build", "the builds (cmake -G Ninja)"),
    Entry(B, "command", "pkg-config", "pkgconf", "CMakeLists.txt (ODE through pkg-config)"),
    Entry(B, "command", "git", "git", "working with the repository"),
    Entry(B, "command", "yes", "coreutils", "bench/ros/measure_recording.py (CPU burners)"),
    Entry(B, "command", "clang++", "clang", "scripts/fuzz.sh (libFuzzer harnesses)"),
    Entry(B, "file", "/usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a",
          "libclang-rt-14-dev", "scripts/fuzz.sh (-fsanitize=fuzzer)"),
    # -- C++ libraries
    Entry(B, "file", "/usr/share/eigen3/cmake/Eigen3Config.cmake", "libeigen3-dev",
          "CMakeLists.txt (the core)"),
    Entry(B, "file", "/usr/lib/*/cmake/yaml-cpp/yaml-cpp-config.cmake", "libyaml-cpp-dev",
          "CMakeLists.txt (the loaders)"),
    Entry(B, "file", "/usr/share/cmake/CLI11/CLI11Config.cmake", "libcli11-dev",
          "CMakeLists.txt (the apps)"),
    Entry(B, "file", "/usr/share/cmake/nlohmann_json/nlohmann_jsonConfig.cmake",
          "nlohmann-json3-dev", "src/apps/CMakeLists.txt"),
    Entry(B, "file", "/usr/lib/*/pkgconfig/ode.pc", "libode-dev", "CMakeLists.txt (the plant)"),
    Entry(B, "file", "/usr/lib/*/cmake/Ceres/CeresConfig.cmake", "libceres-dev",
          "src/calibration (lpv_calibrate)"),
    Entry(B, "file", "/usr/lib/*/cmake/GTest/GTestConfig.cmake", "libgtest-dev",
          "tests/CMakeLists.txt"),
    Entry(B, "file", "/usr/include/gmock/gmock.h", "libgmock-dev", "tests/CMakeLists.txt"),
    Entry(B, "file", "/usr/lib/*/cmake/benchmark/benchmarkConfig.cmake", "libbenchmark-dev",
          "bench/"),
    # -- ROS 1: catkin's CMake and the C++ packages of ros/CMakeLists.txt's find_package(catkin)
    Entry(B, "package", "ros-core-dev", "ros-core-dev", "the ROS 1 core development set"),
    Entry(B, "file", "/usr/share/catkin/cmake/catkinConfig.cmake", "catkin",
          "CMakeLists.txt, ros/CMakeLists.txt (catkin's CMake)"),
    Entry(B, "module", "catkin_pkg", "python3-catkin-pkg", "catkin's CMake (package.xml)"),
    Entry(B, "module", "em", "python3-empy", "catkin's CMake (its templates)"),
    Entry(B, "file", "/usr/lib/*/cmake/roscpp/roscppConfig.cmake", "libroscpp-dev",
          "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/lib/*/cmake/rosbag/rosbagConfig.cmake", "librosbag-dev",
          "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/lib/*/cmake/tf2/tf2Config.cmake", "libtf2-dev",
          "ros/src/conversions.hpp, frames.hpp (tf2/utils.h, tf2/exceptions.h)"),
    Entry(B, "file", "/usr/lib/*/cmake/tf2_ros/tf2_rosConfig.cmake", "libtf2-ros-dev",
          "ros/CMakeLists.txt, ros/src/controller_node.cpp (tf2_ros::Buffer, TransformListener)"),
    Entry(B, "file", "/usr/share/message_generation/cmake/message_generationConfig.cmake",
          "ros-message-generation", "ros/CMakeLists.txt (generate_messages)"),
    Entry(B, "file", "/usr/share/message_runtime/cmake/message_runtimeConfig.cmake",
          "ros-message-runtime", "ros/CMakeLists.txt (catkin_package)"),
    Entry(B, "file", "/usr/share/genmsg/cmake/genmsgConfig.cmake", "python3-genmsg",
          "ros/CMakeLists.txt (generate_messages)"),
    Entry(B, "file", "/usr/share/gencpp/cmake/gencppConfig.cmake", "python3-gencpp",
          "ros/CMakeLists.txt (the C++ messages)"),
    Entry(B, "file", "/usr/share/std_msgs/cmake/std_msgsConfig.cmake", "libstd-msgs-dev",
          "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/share/geometry_msgs/cmake/geometry_msgsConfig.cmake",
          "libgeometry-msgs-dev", "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/share/nav_msgs/cmake/nav_msgsConfig.cmake", "libnav-msgs-dev",
          "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/share/sensor_msgs/cmake/sensor_msgsConfig.cmake", "libsensor-msgs-dev",
          "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/share/visualization_msgs/cmake/visualization_msgsConfig.cmake",
          "libvisualization-msgs-dev", "ros/CMakeLists.txt (the plant's heightfield marker)"),
    Entry(B, "file", "/usr/share/diagnostic_msgs/cmake/diagnostic_msgsConfig.cmake",
          "libdiagnostic-msgs-dev", "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/lib/*/cmake/diagnostic_updater/diagnostic_updaterConfig.cmake", "libdiagnostic-updater-dev", "ros/CMakeLists.txt (controller diagnostics)"),
    Entry(B, "file", "/usr/share/rosgraph_msgs/cmake/rosgraph_msgsConfig.cmake",
          "libros-rosgraph-msgs-dev", "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/share/tf2_msgs/cmake/tf2_msgsConfig.cmake", "libtf2-msgs-dev",
          "ros/CMakeLists.txt"),
    Entry(B, "file", "/usr/lib/*/cmake/actionlib/actionlibConfig.cmake", "libactionlib-dev",
          "ros/CMakeLists.txt, ros/src/controller_node.cpp (the FollowPath action server)"),
    Entry(B, "file", "/usr/share/actionlib_msgs/cmake/actionlib_msgsConfig.cmake",
          "libactionlib-msgs-dev", "ros/CMakeLists.txt (add_action_files)"),
    Entry(B, "file", "/usr/include/dynamic_reconfigure/server.h",
          "libdynamic-reconfigure-config-init-mutex-dev",
          "ros/CMakeLists.txt, ros/cfg/Controller.cfg (the controller's ~tuning server)"),
    # -- ROS 1: commands the tests and tools run
    Entry(B, "command", "roscore", "python3-roslaunch", "tests/ros/ros_harness.py"),
    Entry(B, "command", "roslaunch", "python3-roslaunch",
          "tests/ros, tools/bag_metrics.py (reproduce.sh --ros), bench/ros/measure_performance.py"),
    Entry(B, "command", "rosparam", "python3-rosparam", "tests/ros/ros_harness.py"),
    Entry(B, "command", "rosnode", "python3-rosnode", "bench/ros/measure_performance.py"),
    Entry(B, "command", "rosbag", "python3-rosbag", "inspecting the bags of sim.launch record:=true"),
    Entry(B, "command", "catkin_make_isolated", "catkin",
          "tests/packaging/test_install_space.py (the catkin workspace build)"),
    Entry(B, "command", "rospack", "rospack-tools", "tests/packaging/test_install_space.py"),
    Entry(B, "command", "rosrun", "rosbash",
          "the docs' rosrun commands (follow_path_client.py, dynparam, the bag tools, "
          "terrain_markers.py)"),
    # -- ROS 1: Python modules (imported by Debian's python3, or by the venv that sees it)
    Entry(B, "module", "rospy", "python3-rospy",
          "tests/ros, tests/python/test_bag_*.py, ros/scripts/terrain_markers.py"),
    Entry(B, "module", "rosbag", "python3-rosbag",
          "tools/bag_metrics.py, tools/bag_to_imu_csv.py, tests/ros/test_sim_lockstep.py"),
    Entry(B, "module", "roslz4", "python3-roslz4",
          "reading the LZ4-compressed bags of sim.launch record:=true (rosbag imports it)"),
    Entry(B, "module", "genpy", "python3-genpy", "the Python messages (lpv_tracker.msg too)"),
    Entry(B, "module", "yaml", "python3-yaml", "ros/scripts/terrain_markers.py (Debian's python3)"),
    Entry(B, "module", "std_msgs", "python3-std-msgs",
          "ros/scripts/terrain_markers.py, tests/python/test_bag_to_imu_csv.py"),
    Entry(B, "module", "geometry_msgs", "python3-geometry-msgs",
          "tests/ros/test_input_faults.py, test_plant_cmd_faults.py, test_reference_topic.py, "
          "ros/scripts/terrain_markers.py"),
    Entry(B, "module", "nav_msgs", "python3-nav-msgs",
          "tests/ros/test_input_faults.py, test_plant_cmd_faults.py, test_reference_topic.py, "
          "ros/scripts/terrain_markers.py"),
    Entry(B, "module", "sensor_msgs", "python3-sensor-msgs",
          "tests/ros/test_input_faults.py, tests/python/test_bag_to_imu_csv.py"),
    Entry(B, "module", "diagnostic_msgs", "python3-diagnostic-msgs",
          "tests/ros/test_input_faults.py"),
    Entry(B, "module", "rosgraph_msgs", "python3-rosgraph-msgs",
          "tests/ros/test_plant_cmd_faults.py"),
    Entry(B, "module", "tf2_msgs", "python3-tf2-msgs",
          "the /tf messages of sim.launch's bags, tests/ros/test_imu_frames.py, "
          "test_path_frames.py (/tf_static)"),
    Entry(B, "module", "visualization_msgs", "python3-visualization-msgs",
          "ros/scripts/terrain_markers.py"),
    Entry(B, "module", "rosgraph", "python3-rosgraph",
          "ros/scripts/follow_path_client.py (whether a master is up, within --timeout)"),
    Entry(B, "module", "actionlib", "python3-actionlib",
          "ros/scripts/follow_path_client.py, tests/ros/test_follow_path_action.py"),
    Entry(B, "module", "actionlib_msgs", "python3-actionlib-msgs",
          "the generated lpv_tracker FollowPath action messages (Python)"),
    Entry(B, "module", "dynamic_reconfigure", "python3-dynamic-reconfigure",
          "ros/cfg/Controller.cfg (generator), tests/ros/test_reconfigure.py (client)"),
    # -- ROS 1: the rest of what package.xml's keys resolve to (Debian's rosdep maps a ROS
    #    package to its C++ and Python packages), so that `rosdep check` is clean
    Entry(B, "command", "rosdep", "python3-rosdep2",
          "tests/python/test_rosdep_keys.py (rosdep check of package.xml)"),
    Entry(B, "module", "tf2_py", "python3-tf2", "package.xml (key tf2)"),
    Entry(B, "module", "tf2_ros", "python3-tf2-ros", "package.xml (key tf2_ros)"),
    Entry(B, "module", "diagnostic_updater", "python3-diagnostic-updater",
          "package.xml (key diagnostic_updater)"),
    Entry(B, "file", "/usr/share/tf2_msgs/action/LookupTransform.action", "ros-tf2-msgs",
          "package.xml (key tf2_msgs)"),
    # -- Python: the venv
    Entry(B, "package", "python3-venv", "python3-venv",
          "scripts/setup.sh (/usr/bin/python3 -m venv: ensurepip)"),
    Entry(B, "package", "python3-dev", "python3-dev",
          "pip installs into the venv (a wheel built from source)"),
    # -- rviz:=true of sim.launch (LPV_WITH_RVIZ=1)
    Entry(R, "file", "/usr/share/rviz/package.xml", "rviz", "ros/launch/sim.launch (rviz:=true)"),
    Entry(R, "file", "/usr/share/robot_state_publisher/package.xml", "ros-robot-state-publisher",
          "ros/launch/sim.launch (rviz:=true)"),
    Entry(R, "package", "librviz-dev", "librviz-dev", "package.xml (key rviz)"),
    Entry(R, "package", "librobot-state-publisher-dev", "librobot-state-publisher-dev",
          "package.xml (key robot_state_publisher)"),
]
# fmt: on
#: Where commands are looked up: Debian's, not a pyenv shim or /usr/local.
COMMAND_PATH = "/usr/bin:/bin:/usr/sbin:/sbin"

_IMPORT_PROBE = r"""
import importlib, json, sys
out = {}
for name in sys.argv[1:]:
    try:
        importlib.import_module(name)
        out[name] = None
    except BaseException as exc:  # a broken install may raise anything
        out[name] = f"{type(exc).__name__}: {exc}"
print(json.dumps(out))
"""


def selected(table: Sequence[Entry], rviz: bool) -> List[Entry]:
    return [e for e in table if e.group == "base" or (rviz and e.group == "rviz")]


def packages(table: Sequence[Entry], rviz: bool) -> List[str]:
    """The Debian packages of the selected entries, each once, in table order."""
    return list(dict.fromkeys(e.package for e in selected(table, rviz)))


def dpkg_installed(package: str) -> bool:
    try:
        r = subprocess.run(["dpkg-query", "-W", "-f=${Status}", package], capture_output=True,
                           text=True)  # fmt: skip
    except OSError:
        return False
    return r.returncode == 0 and "install ok installed" in r.stdout


def import_errors(modules: Sequence[str], python: str) -> dict:
    """{module: None, or why it cannot be imported} with the interpreter `python`."""
    if not modules:
        return {}
    if not (os.path.isfile(python) and os.access(python, os.X_OK)):
        return {m: f"no interpreter {python}" for m in modules}
    r = subprocess.run([python, "-c", _IMPORT_PROBE, *modules], capture_output=True, text=True,
                       stdin=subprocess.DEVNULL)  # fmt: skip
    try:
        return json.loads(r.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        why = (r.stderr.strip().splitlines() or [f"exit status {r.returncode}"])[-1]
        return {m: f"{python} failed: {why}" for m in modules}


def problems(entries: Sequence[Entry], python: str = "/usr/bin/python3") -> List[str]:
    """One "missing: PACKAGE (for PROBE, used by ...)" line per entry that is not satisfied."""
    errors = import_errors([e.probe for e in entries if e.kind == "module"], python)
    out = []
    for e in entries:
        if e.kind == "module":
            why = errors.get(e.probe)
        elif e.kind == "command":
            why = None if shutil.which(e.probe, path=COMMAND_PATH) else f"no {e.probe} in PATH"
        elif e.kind == "file":
            why = None if glob.glob(e.probe) else f"no file {e.probe}"
        elif e.kind == "package":
            why = None if dpkg_installed(e.probe) else "not installed (dpkg)"
        else:
            raise ValueError(f"unknown kind {e.kind!r} of {e}")
        if why is not None:
            kind = {"module": "Python module", "command": "command"}.get(e.kind, e.kind)
            out.append(f"missing: {e.package} (for {kind} {e.probe}, used by {e.used_by}): {why}")
    return out


def main(argv: Optional[Sequence[str]] = None, table: Sequence[Entry] = TABLE) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rviz", action="store_true",
                    help="also the rviz set (default: on when LPV_WITH_RVIZ=1)")  # fmt: skip
    ap.add_argument("--packages", action="store_true",
                    help="print the Debian packages, one a line, and exit")  # fmt: skip
    ap.add_argument("--python", default="/usr/bin/python3",
                    help="interpreter that must import the Python modules")  # fmt: skip
    args = ap.parse_args(argv)
    rviz = args.rviz or os.environ.get("LPV_WITH_RVIZ") == "1"
    if args.packages:
        print("\n".join(packages(table, rviz)))
        return 0
    entries = selected(table, rviz)
    missing = problems(entries, args.python)
    for line in missing:
        print(line, file=sys.stderr)
    if missing:
        need = list(dict.fromkeys(line.split()[1] for line in missing))
        print(f"check_install: {len(missing)} of {len(entries)} checks failed; install the "
              f"Debian packages {' '.join(need)} (scripts/setup.sh installs the whole list"
              + (", LPV_WITH_RVIZ=1 the rviz set" if rviz else "") + ")",
              file=sys.stderr)  # fmt: skip
        return 1
    print(f"check_install: all {len(entries)} checks passed ({len(packages(table, rviz))} Debian "
          "packages" + (", rviz set included" if rviz else "") + ")")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
