# Google Benchmark micro-benchmarks of the core step functions (build Release).
#   lpv_tracker_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
add_executable(lpv_tracker_bench bench_core.cpp)
target_link_libraries(lpv_tracker_bench PRIVATE lpv_tracker::lpv_tracker benchmark::benchmark)
target_compile_options(lpv_tracker_bench PRIVATE -Wall -Wextra)
