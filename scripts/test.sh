#!/usr/bin/env bash
# The whole test suite: installs what it needs, builds, runs every ctest label and pytest, then
# the unit and sim tests under sanitizers (scripts/sanitize.sh) and the loader fuzzers
# (scripts/fuzz.sh; the main job, scripts/reproduce.sh, does not fuzz: its report quotes the
# summary.json that fuzz.sh leaves in build-fuzz/fuzz-run/).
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

# Robustness: the unit and sim tests again under ASan + UBSan, then every loader fuzzed.
"$root/scripts/sanitize.sh" "$root/build-asan"
"$root/scripts/fuzz.sh" 20
