#!/usr/bin/env bash
# The main job: reproduces the paper's two experiments on the ODE plant and writes out/report/.
#   scripts/reproduce.sh [extra options of tools/reproduce.py]
# One build (Release, build/); no fuzzing, which is test-suite work (scripts/test.sh runs
# scripts/fuzz.sh): the report quotes fuzz.sh's latest summary.json when there is one.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$root/build
"$root/scripts/setup.sh" "$build"
export PATH=/usr/bin:$PATH
"$root/.venv/bin/python" "$root/tools/reproduce.py" --lpv-sim "$build/src/apps/lpv_sim" \
  --out "$root/out" "$@"
echo "== report: $root/out/report/report.md"
