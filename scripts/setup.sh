#!/usr/bin/env bash
# Installs everything lpv_tracker needs on Debian 12 and builds it.
#   scripts/setup.sh [BUILD_DIR]      (default: build)
#   LPV_WITH_RVIZ=1 scripts/setup.sh  also rviz and robot_state_publisher for
#                                     `roslaunch lpv_tracker sim.launch rviz:=true` (Qt, OGRE: large)
#   scripts/setup.sh --print-packages only print the Debian packages it installs (one a line)
# - the Debian packages of scripts/check_install.py's table (skipped when all are present), run
#   as root or through sudo; then check_install.py checks them (exit 1 naming a missing one)
# - the Python venv .venv (made with /usr/bin/python3 so it sees rospy/rosbag), tools/requirements.txt
#   and the package tools/ installed editable (pip install -e tools/ --no-deps)
# - a Release build with -j2 (cmake's output in BUILD_DIR/configure.log)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
print_only=0
if [ "${1:-}" = --print-packages ]; then print_only=1; shift; fi
build=${1:-$root/build}

# The Debian packages: the table of scripts/check_install.py (the one list; with LPV_WITH_RVIZ=1
# also its rviz set), which needs Debian's python3 itself.
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
apt_updated=0
apt_install_missing() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -gt 0 ] || return 0
  echo "== installing ${#missing[@]} Debian packages: ${missing[*]}"
  if [ "$apt_updated" = 0 ]; then
    "${sudo_cmd[@]}" apt-get update -q
    apt_updated=1
  fi
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends \
    "${missing[@]}"
}
check_install=$root/scripts/check_install.py
[ -x /usr/bin/python3 ] || apt_install_missing python3
mapfile -t apt_packages < <(/usr/bin/python3 "$check_install" --packages)
[ ${#apt_packages[@]} -gt 0 ] || { echo "setup: $check_install listed no package" >&2; exit 1; }
if [ "$print_only" = 1 ]; then printf '%s\n' "${apt_packages[@]}"; exit 0; fi
apt_install_missing "${apt_packages[@]}"

# ROS's Python tools and catkin's CMake need Debian's interpreter, not a pyenv one.
export PATH=/usr/bin:$PATH
venv=$root/.venv
if [ ! -x "$venv/bin/python" ]; then
  echo "== creating the Python venv $venv"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
# The pinned tools/requirements.txt, then the package tools/ (lpv_tracker_tools, its commands
# .venv/bin/lpv-synth, lpv-reproduce, ...) editable: skipped when neither file changed and the
# package is installed (an edit of its modules needs no reinstall).
stamp=$venv/.requirements.sha
want=$(cat "$root/tools/requirements.txt" "$root/tools/pyproject.toml" | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ] || [ ! -x "$venv/bin/lpv-reproduce" ]; then
  echo "== installing tools/requirements.txt and the package tools/ (editable) into the venv"
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$root/tools/requirements.txt"
  # With the venv's own setuptools (offline), else in pip's isolated build environment.
  "$venv/bin/pip" install -q --disable-pip-version-check --no-deps --no-build-isolation \
    -e "$root/tools" 2>/dev/null ||
    "$venv/bin/pip" install -q --disable-pip-version-check --no-deps -e "$root/tools"
  echo "$want" >"$stamp"
fi

# Before the build: a missing package is named here, not by a test dying on an import (or by
# CMake quietly building without ROS).
echo "== checking the install (scripts/check_install.py)"
/usr/bin/python3 "$check_install"

echo "== building in $build"
mkdir -p "$build"
configure_log=$build/configure.log
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DPython3_EXECUTABLE=/usr/bin/python3 -DPYTHON_EXECUTABLE=/usr/bin/python3 >"$configure_log" 2>&1 ||
  { cat "$configure_log"; exit 1; }
grep -E "lpv_tracker:" "$configure_log" || true
cmake --build "$build" -j2
