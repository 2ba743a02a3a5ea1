#!/usr/bin/env bash
# Builds the unit and sim test suites under AddressSanitizer + UndefinedBehaviorSanitizer
# (-fno-sanitize-recover=all: any report fails the test) and runs the ctest labels unit and sim.
#   scripts/sanitize.sh [BUILD_DIR]      (default: build-asan)
# Debug build at -O1 (Eigen's assertions on). The CMake-project tests install_consumer,
# add_subdirectory_consumer and cmake_options are skipped (they build or configure unsanitized
# projects of their own; ctest runs them in build/). Needs what scripts/setup.sh installs.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build-asan}
export PATH=/usr/bin:$PATH
flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"

mkdir -p "$build"
echo "== sanitize: building the unit and sim tests in $build (ASan + UBSan)"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  -DCMAKE_SHARED_LINKER_FLAGS="$flags" -DLPV_TRACKER_ROS=OFF -DLPV_TRACKER_BENCH=OFF \
  -DLPV_TRACKER_EXAMPLES=OFF -DPython3_EXECUTABLE=/usr/bin/python3 \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
# Only the test executables (and what they link), not the apps.
targets=()
for t in lpv_unit_tests lpv_io_tests lpv_node_tests lpv_app_tests lpv_sim_tests lpv_calibration_tests \
         lpv_calibration_sim_tests; do
  if cmake --build "$build" --target help | grep -q "^$t:"; then targets+=("$t"); fi
done
cmake --build "$build" -j2 --target "${targets[@]}"

echo "== sanitize: ctest -L 'unit|sim' (${targets[*]})"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:strict_init_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$build" -L 'unit|sim' -E '^(install_consumer|add_subdirectory_consumer|cmake_options)$' --output-on-failure -j2 \
  --timeout 1200
