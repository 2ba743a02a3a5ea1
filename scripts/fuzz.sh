#!/usr/bin/env bash
# Builds the libFuzzer harnesses of the loaders (tests/fuzz) with clang, ASan and UBSan, and runs
# each for a bounded time, starting from its corpus tests/fuzz/corpus/<loader> (which includes
# every input that once crashed a loader).
#   scripts/fuzz.sh [SECONDS_PER_HARNESS]      (default 20; build dir: $LPV_FUZZ_BUILD or build-fuzz)
# Exit 1 on the first crash, leak, timeout or uncaught non-ConfigError exception; the input is
# left in BUILD/fuzz-run/<loader>/artifacts/. Needs clang and libclang-rt-14-dev (scripts/setup.sh).
# The fuzzers' random seed is fixed ($LPV_FUZZ_SEED, default 1) so that a test run explores the
# same inputs every time (a slower machine only fewer of them); set another seed to explore.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${LPV_FUZZ_BUILD:-$root/build-fuzz}
secs=${1:-20}
seed=${LPV_FUZZ_SEED:-1}
export PATH=/usr/bin:$PATH

mkdir -p "$build"
echo "== fuzz: building the harnesses in $build (clang, -fsanitize=fuzzer,address,undefined)"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS=-O1 -DLPV_TRACKER_FUZZ=ON -DLPV_TRACKER_TESTS=OFF \
  -DLPV_TRACKER_EXAMPLES=OFF -DLPV_TRACKER_BENCH=OFF -DLPV_TRACKER_ROS=OFF \
  -DLPV_TRACKER_CALIB=OFF >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target lpv_fuzzers -j2

status=0
printf '%-12s %8s %12s %10s %8s\n' loader seconds executions exec/s corpus
for loader in gain robot scenario calibration; do
  work=$build/fuzz-run/$loader
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts" "$work/tmp"
  seeds=$(find "$root/tests/fuzz/corpus/$loader" -type f | wc -l)
  # New inputs go to $work/corpus; the checked-in corpus is only read.
  if ! TMPDIR=$work/tmp ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    "$build/tests/fuzz/fuzz_${loader}_file" -max_total_time="$secs" -seed="$seed" -timeout=10 \
    -rss_limit_mb=2048 -max_len=8192 -dict="$root/tests/fuzz/yaml.dict" -print_final_stats=1 -artifact_prefix="$work/artifacts/" \
    "$work/corpus" "$root/tests/fuzz/corpus/$loader" >"$work/log" 2>&1; then
    echo "== fuzz: $loader FAILED; input(s) in $work/artifacts/:"
    ls -l "$work/artifacts"
    tail -n 60 "$work/log"
    status=1
    continue
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -n 1)
  took=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$work/log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log" | tail -n 1)
  printf '%-12s %8s %12s %10s %8s\n' "$loader" "${took:-?}" "${runs:-?}" "${rate:-?}" "$seeds"
done
exit $status
