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
