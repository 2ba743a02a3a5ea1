#!/usr/bin/env bash
# Optional: fetches five trials of the BROAD dataset (Laidig, Caruso, Cereatti, Seel, "BROAD - A
# Benchmark for Robust Inertial Orientation Estimation", Data 6(7), 2021,
# doi:10.3390/data6070072; CC-BY-4.0) from its public GitHub repository into data/broad/
# (git-ignored), with its trials.json, README, LICENSE and the authors' result summaries, for
#   lpv-broad-eval data/broad --out out/broad
#   scripts/fetch_broad.sh [DEST]        (default data/broad; $BROAD_URL overrides the source)
# Needs curl and the network; no test needs it (they use the excerpt in tests/data/broad/).
# Exit 0 fetched (files already there are kept), 1 a download failed (offline: a clear message,
# partial files removed), 2 bad usage.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dest=${1:-$root/data/broad}
base=${BROAD_URL:-https://raw.githubusercontent.com/dlaidig/broad/HEAD}
if [ $# -gt 1 ]; then
  echo "usage: scripts/fetch_broad.sh [DEST]" >&2
  exit 2
fi
if ! command -v curl > /dev/null; then
  echo "fetch_broad.sh: error: curl is not installed" >&2
  exit 1
fi
trials="02_undisturbed_slow_rotation_B 07_undisturbed_fast_rotation_B
10_undisturbed_slow_translation_A 15_undisturbed_fast_translation_A 24_disturbed_tapping_A"
files="README.md LICENSE data_mat/trials.json example_code/LICENSE example_code/broad_utils.py
example_code/out/results_madgwick_average_rmse.json
example_code/out/results_mahony_average_rmse.json"
for t in $trials; do files="$files data_mat/$t.mat"; done

fetch() {  # fetch PATH: $base/PATH -> $dest/PATH, through a temporary file
  local path=$1 out=$dest/$1
  [ -s "$out" ] && return 0
  mkdir -p "$(dirname "$out")"
  if ! curl -fsSL --connect-timeout 10 --max-time 300 -o "$out.part" "$base/$path"; then
    rm -f "$out.part"
    echo "fetch_broad.sh: error: cannot download $base/$path (offline, or the repository" \
      "moved: set BROAD_URL, or copy the dataset into $dest by hand)" >&2
    return 1
  fi
  case $path in
    *.mat)
      if [ "$(head -c 6 "$out.part")" != "MATLAB" ]; then
        rm -f "$out.part"
        echo "fetch_broad.sh: error: $base/$path is not a Matlab file (a Git LFS pointer or" \
          "an error page?)" >&2
        return 1
      fi ;;
  esac
  mv "$out.part" "$out"
}

for f in $files; do
  fetch "$f" || exit 1
done
echo "fetch_broad.sh: BROAD trials in $dest (CC-BY-4.0, see $dest/LICENSE)"
