#!/usr/bin/env bash
# Builds the libFuzzer harnesses of the loaders (tests/fuzz) with clang, ASan and UBSan, and runs
# each for a bounded time, starting from its corpus tests/fuzz/corpus/<loader> (which includes
# every input that once crashed a loader).
#   scripts/fuzz.sh [SECONDS_PER_HARNESS]      (default 20; build dir: $LPV_FUZZ_BUILD or build-fuzz)
# Exit 1 on the first crash, leak, timeout or uncaught non-ConfigError exception; the input is
# left in BUILD/fuzz-run/<loader>/artifacts/. Needs clang and libclang-rt-14-dev (scripts/setup.sh).
# The fuzzers' random seed is fixed ($LPV_FUZZ_SEED, default 1) so that a test run explores the
# same inputs every time (a slower machine only fewer of them); set another seed to explore.
# Besides the console table, BUILD/fuzz-run/summary.json (written atomically once every harness
# has run; removed at the start) gives per loader: status (ok, crash, leak, timeout, oom or
# error), exit code, libFuzzer's seconds and executions, exec/s, wall time, seed and new corpus
# files, the artifacts (inputs that failed) and the log; and the seed, sanitizers and limits,
# when it finished (finished_utc) and the commit it fuzzed. The report of the main job
# (tools/plot_report.py) quotes the latest one; scripts/test.sh runs this script.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${LPV_FUZZ_BUILD:-$root/build-fuzz}
secs=${1:-20}
seed=${LPV_FUZZ_SEED:-1}
sanitizers=fuzzer,address,undefined
max_len=8192
timeout_s=10
rss_limit_mb=2048
export PATH=/usr/bin:$PATH

runs_dir=$build/fuzz-run
summary=$runs_dir/summary.json
mkdir -p "$runs_dir"
rm -f "$summary"  # no stale summary may survive a failed build

# JSON string of $1 (backslash, quote and control characters escaped).
json_str() {
  local s=$1
  s=${s//\\/\\\\}
  s=${s//\"/\\\"}
  s=${s//$'\n'/\\n}
  s=${s//$'\t'/\\t}
  printf '"%s"' "$s"
}
# JSON number of $1, or null when it is not a number (libFuzzer printed no such statistic).
json_num() {
  if [[ $1 =~ ^-?[0-9]+(\.[0-9]+)?$ ]]; then printf '%s' "$1"; else printf null; fi
}

echo "== fuzz: building the harnesses in $build (clang, -fsanitize=$sanitizers)"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS=-O1 -DLPV_TRACKER_FUZZ=ON -DLPV_TRACKER_TESTS=OFF \
  -DLPV_TRACKER_EXAMPLES=OFF -DLPV_TRACKER_BENCH=OFF -DLPV_TRACKER_ROS=OFF \
  -DLPV_TRACKER_CALIB=OFF >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target lpv_fuzzers -j2

status=0
entries=()
printf '%-12s %8s %12s %10s %8s\n' loader seconds executions exec/s corpus
for loader in gain robot scenario calibration; do
  work=$runs_dir/$loader
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts" "$work/tmp"
  seeds=$(find "$root/tests/fuzz/corpus/$loader" -type f | wc -l)
  start=$(date +%s.%N)
  rc=0
  # New inputs go to $work/corpus; the checked-in corpus is only read.
  TMPDIR=$work/tmp ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    "$build/tests/fuzz/fuzz_${loader}_file" -max_total_time="$secs" -seed="$seed" \
    -timeout="$timeout_s" -rss_limit_mb="$rss_limit_mb" -max_len="$max_len" \
    -dict="$root/tests/fuzz/yaml.dict" -print_final_stats=1 -artifact_prefix="$work/artifacts/" \
    "$work/corpus" "$root/tests/fuzz/corpus/$loader" >"$work/log" 2>&1 || rc=$?
  wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
  # (libFuzzer prints its final statistics on a crash too; "Done" only when the time is up.)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -n 1)
  took=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$work/log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log" | tail -n 1)
  new=$(find "$work/corpus" -type f | wc -l)
  artifacts=()
  while IFS= read -r f; do artifacts+=("$f"); done < <(find "$work/artifacts" -type f -printf '%f\n' | sort)
  state=ok
  if [ "$rc" -ne 0 ] || [ ${#artifacts[@]} -gt 0 ]; then
    state=error  # e.g. a harness that cannot start; the artifact's prefix names the failure
    case "${artifacts[0]:-}" in
      crash-*) state=crash ;; leak-*) state=leak ;; timeout-*) state=timeout ;; oom-*) state=oom ;;
    esac
    echo "== fuzz: $loader FAILED ($state, exit status $rc); input(s) in $work/artifacts/:"
    ls -l "$work/artifacts"
    tail -n 60 "$work/log"
    status=1
  else
    printf '%-12s %8s %12s %10s %8s\n' "$loader" "${took:-?}" "${runs:-?}" "${rate:-?}" "$seeds"
  fi
  names=()
  for f in "${artifacts[@]}"; do names+=("$(json_str "$f")"); done
  entries+=("$(printf '    {"loader": %s, "harness": %s, "status": %s, "exit_code": %d, "seconds": %s, "wall_time_s": %s, "executions": %s, "exec_per_s": %s, "seed_corpus_files": %d, "new_corpus_files": %d, "crashes": %d, "artifacts": [%s], "log": %s}' \
    "$(json_str "$loader")" "$(json_str "$build/tests/fuzz/fuzz_${loader}_file")" "$(json_str "$state")" \
    "$rc" "$(json_num "${took:-}")" "$(json_num "$wall")" "$(json_num "${runs:-}")" \
    "$(json_num "${rate:-}")" "$seeds" "$new" "${#artifacts[@]}" \
    "$(IFS=,; echo "${names[*]:-}")" "$(json_str "$work/log")")")
done

tmp=$(mktemp "$runs_dir/.summary.json.XXXXXX")
{
  printf '{\n  "tool": "scripts/fuzz.sh",\n  "status": %s,\n' "$(json_str "$([ $status -eq 0 ] && echo ok || echo failed)")"
  printf '  "finished_utc": %s,\n  "commit": %s,\n' "$(json_str "$(date -u +%Y-%m-%dT%H:%M:%SZ)")" \
    "$(json_str "$(git -C "$root" describe --always --dirty 2>/dev/null || echo unknown)")"
  printf '  "seconds_per_harness": %s,\n  "seed": %s,\n  "sanitizers": %s,\n' \
    "$(json_num "$secs")" "$(json_num "$seed")" "$(json_str "$sanitizers")"
  printf '  "max_len": %d,\n  "timeout_s": %d,\n  "rss_limit_mb": %d,\n  "build": %s,\n' \
    "$max_len" "$timeout_s" "$rss_limit_mb" "$(json_str "$build")"
  printf '  "loaders": [\n'
  for i in "${!entries[@]}"; do
    printf '%s%s\n' "${entries[$i]}" "$([ "$i" -lt $((${#entries[@]} - 1)) ] && echo ,)"
  done
  printf '  ]\n}\n'
} >"$tmp"
chmod 644 "$tmp"
mv -f "$tmp" "$summary"
echo "== fuzz: summary in $summary"
exit $status
