#!/usr/bin/env bash
# Compares the metrics.json of two lpv_sim builds over the shipped scenarios and the options that
# change what the metrics see: byte for byte but for the timing keys (wall_time_s,
# real_time_factor); the one run with a trace also compares trace.csv and imu.csv. For a change
# that must not move an output (e.g. how the metrics are computed, or the plant's speed).
#   scripts/compare_sim_metrics.sh BASE_LPV_SIM NEW_LPV_SIM [WORK_DIR]
# Exit 0: all equal; 1: a run failed or a metrics.json differs (the diff is printed); 2: usage.
set -u
if [[ $# -lt 2 || ! -x "$1" || ! -x "$2" ]]; then
  echo "usage: $0 BASE_LPV_SIM NEW_LPV_SIM [WORK_DIR]  (both executable)" >&2
  exit 2
fi
base=$1 new=$2
work=${3:-$(mktemp -d)}
repo=$(cd "$(dirname "$0")/.." && pwd)
sc=$repo/config/scenarios
mkdir -p "$work"

# name|scenario|options
cases=()
for s in paper_ramps paper_curve scheduling_sweep arc_flat arc_on_plane_20 arc_on_plane_30 \
         side_slope_20 rolling_hills short_test faults/big_push faults/imu_dropout \
         faults/gyro_bias_step faults/accel_spikes; do
  for c in lpv nonlinear linear; do cases+=("$s|--controller $c"); done
done
for e in accel gyro truth inclination; do cases+=("paper_ramps|--estimator $e"); done
cases+=("paper_ramps|--estimator inclination --inclination-no-odometry"
        "paper_ramps|--pose-source odometry" "paper_ramps|--pose-source odometry-tilt"
        "paper_ramps|--no-tilt-compensation" "paper_ramps|--body-rate --wheel-slope"
        "paper_ramps|--governor on" "paper_ramps|--innovation-gate 9"
        "rolling_hills_heightfield|--controller lpv" "paper_ramps|--trace")

status=0 n=0
strip() { grep -v -E '^  "(wall_time_s|real_time_factor)":' "$1"; }
for entry in "${cases[@]}"; do
  s=${entry%%|*} opts=${entry#*|}
  trace=--no-trace
  if [[ $opts == --trace ]]; then trace="" opts=""; fi
  name=$(echo "$s $opts" | tr -c 'A-Za-z0-9_\n-' '_')
  for which in base new; do
    bin=$base
    [[ $which == new ]] && bin=$new
    # shellcheck disable=SC2086
    if ! "$bin" --scenario "$sc/$s.yaml" $opts $trace -q --out "$work/$which/$name" \
        2>"$work/$which-$name.err"; then
      echo "FAIL ($which run): $s $opts: $(tail -1 "$work/$which-$name.err")"
      status=1
    fi
  done
  n=$((n + 1))
  if ! diff <(strip "$work/base/$name/metrics.json") <(strip "$work/new/$name/metrics.json"); then
    echo "DIFFERS: $s $opts"
    status=1
  fi
  if [[ -z $trace ]]; then
    for f in trace.csv imu.csv; do
      if ! cmp "$work/base/$name/$f" "$work/new/$name/$f"; then
        echo "DIFFERS: $s $opts: $f"
        status=1
      fi
    done
  fi
done
[[ $status == 0 ]] && echo "all $n metrics.json equal (timing keys aside)"
exit $status
