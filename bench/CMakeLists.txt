# Google Benchmark micro-benchmarks of the core step functions (build Release).
#   lpv_tracker_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
add_executable(lpv_tracker_bench bench_core.cpp)
target_link_libraries(lpv_tracker_bench PRIVATE lpv_tracker::lpv_tracker benchmark::benchmark
                      lpv_tracker_warnings)

# The closed loop on the ODE plant (plant + IMU + estimators + controller), and the bare plant.
if(TARGET lpv_tracker::sim)
  add_executable(lpv_tracker_bench_sim bench_closed_loop.cpp)
  target_link_libraries(lpv_tracker_bench_sim PRIVATE lpv_tracker::sim benchmark::benchmark
                        lpv_tracker_warnings)
  target_compile_definitions(lpv_tracker_bench_sim PRIVATE
    LPV_TRACKER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The benchmarks cannot lie: a Kalman step that is not ok (here --dt=0: every step invalid_dt)
# fails its benchmarks and the binary exits 1; with the default stream they pass and print the
# floor-ratio table. Nothing is timed against a bound (the machine's speed does not matter).
if(LPV_TRACKER_TESTS)
  set(_bench_quick --benchmark_filter=KalmanStep --benchmark_min_time=0.001)
  add_test(NAME bench_invalid_dt_fails_the_kalman_benchmarks
           COMMAND lpv_tracker_bench --dt=0 ${_bench_quick})
  set_tests_properties(bench_invalid_dt_fails_the_kalman_benchmarks PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "ERROR OCCURRED: 'Kalman step not ok'")
  add_test(NAME bench_invalid_dt_exits_1 COMMAND lpv_tracker_bench --dt=0 ${_bench_quick})
  set_tests_properties(bench_invalid_dt_exits_1 PROPERTIES LABELS unit WILL_FAIL TRUE)
  set(_ratio_row "BM_KalmanStep<float> +[0-9.]+ +[0-9.]+ +[0-9.]+ +BM_FloorKalmanStep<float>")
  add_test(NAME bench_streamed_kalman_steps_are_ok COMMAND lpv_tracker_bench ${_bench_quick})
  set_tests_properties(bench_streamed_kalman_steps_are_ok PROPERTIES LABELS unit
                       FAIL_REGULAR_EXPRESSION "ERROR OCCURRED"
                       PASS_REGULAR_EXPRESSION "${_ratio_row}")
  # the side-by-side table (paired_blocks.hpp): ours, the floor and their ratio per row
  set(_paired_row "BM_PairedKalmanStep<float> +[0-9.]+ +[0-9.]+ +[0-9.]+\n")
  add_test(NAME bench_paired_kalman_ratio_is_printed
           COMMAND lpv_tracker_bench --benchmark_filter=PairedKalman --benchmark_min_time=0.001)
  set_tests_properties(bench_paired_kalman_ratio_is_printed PROPERTIES LABELS unit
                       FAIL_REGULAR_EXPRESSION "ERROR OCCURRED"
                       PASS_REGULAR_EXPRESSION "${_paired_row}")
endif()
