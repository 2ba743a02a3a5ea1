# The options of the top-level CMakeLists.txt against missing packages, configure only (no
# build; ROS, tests, benchmarks and examples off unless a case is about them):
#   - set ON by the user with a dependency missing: configuring fails naming all that is missing;
#   - left at the default: the part switches itself off with a STATUS line saying why, and on
#     again at the next configure once the package is there.
#   cmake -DSOURCE_DIR=... -DWORK_DIR=... -DGENERATOR=... -P run.cmake
cmake_minimum_required(VERSION 3.16)
file(REMOVE_RECURSE ${WORK_DIR})
set(base -DLPV_TRACKER_ROS=OFF -DLPV_TRACKER_TESTS=OFF -DLPV_TRACKER_BENCH=OFF
         -DLPV_TRACKER_EXAMPLES=OFF -DLPV_TRACKER_CALIB=OFF)

# configure(NAME EXPECT_RC REGEX... ARGS...): configures into WORK_DIR/NAME, checks the exit
# (0 or 1) and that the output matches every REGEX.
function(configure name expect_rc)
  cmake_parse_arguments(PARSE_ARGV 2 _a "" "" "REGEX;ARGS")
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/${name}
                  -G ${GENERATOR} ${_a_ARGS}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    set(rc 1)
  endif()
  if(NOT rc EQUAL expect_rc)
    message(FATAL_ERROR "${name}: configure returned ${rc}, expected ${expect_rc}:\n${out}${err}")
  endif()
  string(REGEX REPLACE "[ \n]+" " " all "${out}${err}")  # CMake wraps long messages
  foreach(re IN LISTS _a_REGEX)
    if(NOT all MATCHES "${re}")
      message(FATAL_ERROR "${name}: no '${re}' in the output:\n${out}${err}")
    endif()
  endforeach()
  message(STATUS "${name}: ok")
endfunction()

# SIM=ON without CLI11 and yaml-cpp: both named at once (not the first REQUIRED that fails).
configure(sim_on 1 ARGS ${base} -DLPV_TRACKER_SIM=ON -DCMAKE_DISABLE_FIND_PACKAGE_CLI11=TRUE
                        -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=TRUE
  REGEX "LPV_TRACKER_SIM=ON needs yaml-cpp \\(Debian: libyaml-cpp-dev\\), CLI11 \\(Debian: libcli11-dev\\)")
# SIM left at its default without CLI11: OFF with the reason, configure succeeds.
configure(sim_default 0 ARGS ${base} -DCMAKE_DISABLE_FIND_PACKAGE_CLI11=TRUE
  REGEX "lpv_tracker: LPV_TRACKER_SIM=OFF: needs CLI11 \\(Debian: libcli11-dev\\)"
        "lpv_tracker: SIM=OFF ")
# ... and ON again at the next configure of the same directory once CLI11 is found.
configure(sim_default 0 ARGS -DCMAKE_DISABLE_FIND_PACKAGE_CLI11=FALSE
  REGEX "lpv_tracker: SIM=ON ")
# CALIB=ON needs Ceres; TESTS=ON GoogleTest; BENCH=ON Google Benchmark (checked before any
# subdirectory is configured).
configure(calib_on 1 ARGS ${base} -DLPV_TRACKER_CALIB=ON -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=TRUE
  REGEX "LPV_TRACKER_CALIB=ON needs Ceres \\(Debian: libceres-dev\\)")
configure(tests_on 1 ARGS ${base} -DLPV_TRACKER_SIM=OFF -DLPV_TRACKER_TESTS=ON
                          -DCMAKE_DISABLE_FIND_PACKAGE_GTest=TRUE
  REGEX "LPV_TRACKER_TESTS=ON needs GoogleTest \\(Debian: libgtest-dev\\)")
configure(bench_default 0 ARGS -DLPV_TRACKER_ROS=OFF -DLPV_TRACKER_TESTS=OFF
                               -DLPV_TRACKER_SIM=OFF -DCMAKE_DISABLE_FIND_PACKAGE_benchmark=TRUE
  REGEX "LPV_TRACKER_BENCH=OFF: needs Google Benchmark \\(Debian: libbenchmark-dev\\)"
        "BENCH=OFF ")
# FUZZ=ON with a compiler other than clang, ROS=ON without the simulator.
if(NOT CXX_COMPILER_ID MATCHES "Clang")
  configure(fuzz_on 1 ARGS ${base} -DLPV_TRACKER_SIM=OFF -DLPV_TRACKER_FUZZ=ON
    REGEX "LPV_TRACKER_FUZZ=ON needs LPV_TRACKER_SIM=ON \\(the loaders\\), clang")
endif()
configure(ros_on 1 ARGS -DLPV_TRACKER_TESTS=OFF -DLPV_TRACKER_BENCH=OFF -DLPV_TRACKER_SIM=OFF
                        -DLPV_TRACKER_ROS=ON
  REGEX "LPV_TRACKER_ROS=ON needs LPV_TRACKER_SIM=ON \\(the plant node\\)")
file(REMOVE_RECURSE ${WORK_DIR})
