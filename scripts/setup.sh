#!/usr/bin/env bash
# Installs everything lpv_tracker needs on Debian 12 and builds it.
#   scripts/setup.sh [BUILD_DIR]      (default: build)
#   LPV_WITH_RVIZ=1 scripts/setup.sh  also rviz and robot_state_publisher for
#                                     `roslaunch lpv_tracker sim.launch rviz:=true` (Qt, OGRE: large)
# - apt packages (skipped when all are present), run as root or through sudo
# - the Python venv .venv (made with /usr/bin/python3 so it sees rospy/rosbag), tools/requirements.txt
# - a Release build with -j2
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build}

apt_packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libode-dev libceres-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  ros-core-dev libroscpp-dev libtf2-ros-dev librosbag-dev python3-rosbag
  ros-message-generation ros-message-runtime
  libstd-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libsensor-msgs-dev libdiagnostic-msgs-dev
  libros-rosgraph-msgs-dev libtf2-msgs-dev python3-roslaunch python3-rostest
  python3-venv python3-dev
  clang libclang-rt-14-dev
)
if [ "${LPV_WITH_RVIZ:-0}" = 1 ]; then
  apt_packages+=(rviz ros-robot-state-publisher python3-visualization-msgs)
fi

missing=()
for p in "${apt_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends \
    "${missing[@]}"
fi

# ROS's Python tools and catkin's CMake need Debian's interpreter, not a pyenv one.
export PATH=/usr/bin:$PATH
venv=$root/.venv
if [ ! -x "$venv/bin/python" ]; then
  echo "== creating the Python venv $venv"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
stamp=$venv/.requirements.sha
want=$(sha256sum "$root/tools/requirements.txt" | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "== installing tools/requirements.txt into the venv"
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$root/tools/requirements.txt"
  echo "$want" >"$stamp"
fi

echo "== building in $build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DPython3_EXECUTABLE=/usr/bin/python3 -DPYTHON_EXECUTABLE=/usr/bin/python3 >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
grep -E "lpv_tracker:" "$build.configure.log" || true
cmake --build "$build" -j2
