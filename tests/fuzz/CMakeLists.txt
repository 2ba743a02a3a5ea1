# libFuzzer harnesses, one per loader of lpv_tracker_io (gain, robot, scenario, calibration).
# clang only (-fsanitize=fuzzer); configured in its own build directory, e.g.
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DLPV_TRACKER_FUZZ=ON
# scripts/fuzz.sh does that and runs each harness for a bounded time on tests/fuzz/corpus/<loader>.
# The top-level CMakeLists.txt checks clang, libFuzzer and LPV_TRACKER_SIM (the loaders).

# The loaders are instrumented for coverage and checked by ASan + UBSan; any UB aborts.
set(_lpv_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer)
target_compile_options(lpv_tracker_io PRIVATE -fsanitize=fuzzer-no-link ${_lpv_fuzz_sanitizers})

foreach(_loader gain robot scenario calibration)
  set(_t fuzz_${_loader}_file)
  add_executable(${_t} ${CMAKE_CURRENT_SOURCE_DIR}/${_t}.cpp)
  target_link_libraries(${_t} PRIVATE lpv_tracker::io lpv_tracker_warnings)
  target_compile_definitions(${_t} PRIVATE LPV_TRACKER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${_t} PRIVATE -fsanitize=fuzzer ${_lpv_fuzz_sanitizers})
  target_link_options(${_t} PRIVATE -fsanitize=fuzzer ${_lpv_fuzz_sanitizers})
  list(APPEND _lpv_fuzzers ${_t})
endforeach()
add_custom_target(lpv_fuzzers DEPENDS ${_lpv_fuzzers})
