#!/usr/bin/env bash
# The whole test suite: installs what it needs, builds, runs every ctest label and pytest.
#   scripts/test.sh
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$root/build
"$root/scripts/setup.sh" "$build"
export PATH=/usr/bin:$PATH

echo "== ctest"
ctest --test-dir "$build" --output-on-failure -j2 --timeout 600

echo "== pytest"
LPV_SIM="$build/src/apps/lpv_sim" "$root/.venv/bin/python" -m pytest -q "$root/tests/python"
