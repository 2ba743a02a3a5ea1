cmake_minimum_required(VERSION 3.16)
project(lpv_tracker VERSION 0.1.0 LANGUAGES CXX)

# Trajectory tracking for differential-drive robots on slopes: LPV gain-scheduled control,
# tilt compensation and pitch fusion. See README.md and docs/design.md.

# Top level, or added by another project (add_subdirectory, FetchContent)? Then the parent's
# settings stay as they are (standard, build type, flags) and tests, benchmarks, examples,
# fuzzers and the ROS layer default to OFF; the libraries are usable as lpv_tracker::NAME.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(LPV_TRACKER_IS_TOP_LEVEL ON)
else()
  set(LPV_TRACKER_IS_TOP_LEVEL OFF)
endif()
if(LPV_TRACKER_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# The shipped config files (gains/, robots/, scenarios/, calibration/) once installed, relative
# to the prefix.
set(LPV_TRACKER_INSTALL_CONFIG_DIR ${CMAKE_INSTALL_DATADIR}/lpv_tracker/config)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/lpv_tracker_options.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The project's warning flags, for its own targets only: every library, app, test, benchmark and
# ROS node links it PRIVATE as $<BUILD_INTERFACE:lpv_tracker_warnings> (never exported).
add_library(lpv_tracker_warnings INTERFACE)
target_compile_options(lpv_tracker_warnings INTERFACE
  "$<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall;-Wextra>")

# --- The header-only core: Eigen + std only ---------------------------------------------------
add_library(lpv_tracker INTERFACE)
add_library(lpv_tracker::lpv_tracker ALIAS lpv_tracker)
add_library(lpv_tracker::core ALIAS lpv_tracker)
target_include_directories(lpv_tracker INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lpv_tracker INTERFACE Eigen3::Eigen)
target_compile_features(lpv_tracker INTERFACE cxx_std_17)
set_property(GLOBAL APPEND PROPERTY LPV_TRACKER_EXPORTED lpv_tracker)

# lpv_tracker_library(TARGET COMPONENT): the compiled library TARGET (src/CMakeLists.txt) is the
# component COMPONENT: lpv_tracker::COMPONENT in the build (ALIAS) and once installed (export).
function(lpv_tracker_library target component)
  add_library(lpv_tracker::${component} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${component})
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:lpv_tracker_warnings>)
  set_property(GLOBAL APPEND PROPERTY LPV_TRACKER_EXPORTED ${target})
  set_property(GLOBAL APPEND PROPERTY LPV_TRACKER_COMPONENTS ${component})
endfunction()

# --- Optional parts: each checks all of its dependencies (cmake/lpv_tracker_options.cmake) -----
# LPV_TRACKER_SIM: the loaders (yaml-cpp), wiring, node core, ODE plant and the apps.
lpv_tracker_option_wanted(LPV_TRACKER_SIM ON _want)
set(_missing)
if(_want)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(ODE QUIET IMPORTED_TARGET ode)
  endif()
  find_package(yaml-cpp QUIET)
  find_package(CLI11 QUIET)
  find_package(nlohmann_json 3 QUIET)
  if(NOT PkgConfig_FOUND)
    list(APPEND _missing "pkg-config for ODE (Debian: pkgconf)")
  elseif(NOT ODE_FOUND)
    list(APPEND _missing "ODE (Debian: libode-dev)")
  endif()
  if(NOT yaml-cpp_FOUND)
    list(APPEND _missing "yaml-cpp (Debian: libyaml-cpp-dev)")
  endif()
  if(NOT CLI11_FOUND)
    list(APPEND _missing "CLI11 (Debian: libcli11-dev)")
  endif()
  if(NOT nlohmann_json_FOUND)
    list(APPEND _missing "nlohmann_json 3 (Debian: nlohmann-json3-dev)")
  endif()
endif()
lpv_tracker_option(LPV_TRACKER_SIM
  "Build the loaders, ODE plant and apps (needs ODE, yaml-cpp, CLI11, nlohmann_json)" ON
  MISSING ${_missing})

# LPV_TRACKER_CALIB: pitch-filter calibration (Ceres) and lpv_calibrate.
lpv_tracker_option_wanted(LPV_TRACKER_CALIB ON _want)
set(_missing)
if(_want)
  find_package(Ceres QUIET)
  if(NOT LPV_TRACKER_SIM)
    list(APPEND _missing "LPV_TRACKER_SIM=ON (the loaders)")
  endif()
  if(NOT Ceres_FOUND)
    list(APPEND _missing "Ceres (Debian: libceres-dev)")
  endif()
endif()
lpv_tracker_option(LPV_TRACKER_CALIB "Build the pitch-filter calibration (needs Ceres)" ON
  MISSING ${_missing})

# LPV_TRACKER_ROS: catkin is only looked for when the ROS layer exists and is wanted (its config
# runs Python and needs Debian's python3: docs/design.md section 7). The components are those
# of ros/CMakeLists.txt's find_package(catkin REQUIRED COMPONENTS ...), with their Debian
# packages.
set(_lpv_ros_components
  roscpp:libroscpp-dev rosbag:librosbag-dev tf2:libtf2-dev tf2_ros:libtf2-ros-dev
  tf2_msgs:libtf2-msgs-dev std_msgs:libstd-msgs-dev geometry_msgs:libgeometry-msgs-dev
  nav_msgs:libnav-msgs-dev sensor_msgs:libsensor-msgs-dev diagnostic_msgs:libdiagnostic-msgs-dev
  diagnostic_updater:libdiagnostic-updater-dev rosgraph_msgs:libros-rosgraph-msgs-dev
  message_generation:ros-message-generation)
lpv_tracker_option_wanted(LPV_TRACKER_ROS ${LPV_TRACKER_IS_TOP_LEVEL} _want)
set(_missing)
if(_want)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ros/CMakeLists.txt)
    list(APPEND _missing "the ROS layer ros/CMakeLists.txt")
  endif()
  if(NOT LPV_TRACKER_SIM)
    list(APPEND _missing "LPV_TRACKER_SIM=ON (the plant node)")
  endif()
endif()
if(_want AND NOT _missing)
  # catkin turns BUILD_SHARED_LIBS ON: keep the libraries as they are without ROS. And with
  # the default prefix, `cmake --install` must not write catkin's setup files into /usr/local
  # (an absolute path, even under a --prefix given at install time); a workspace's own install
  # prefix keeps them (its setup.bash and .catkin marker find the package).
  if(NOT DEFINED CATKIN_INSTALL_INTO_PREFIX_ROOT AND CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
    set(CATKIN_INSTALL_INTO_PREFIX_ROOT FALSE)
  endif()
  if(NOT DEFINED _LPV_SHARED_LIBS)
    set(_LPV_SHARED_LIBS "${BUILD_SHARED_LIBS}" CACHE INTERNAL "BUILD_SHARED_LIBS before catkin")
  endif()
  set(_names)
  foreach(_c ${_lpv_ros_components})
    string(REGEX REPLACE ":.*" "" _name ${_c})
    list(APPEND _names ${_name})
  endforeach()
  find_package(catkin QUIET COMPONENTS ${_names})
  set(BUILD_SHARED_LIBS "${_LPV_SHARED_LIBS}")
  if(NOT catkin_FOUND)
    list(APPEND _missing "catkin (Debian: catkin, ros-core-dev)")
  else()
    foreach(_c ${_lpv_ros_components})
      string(REPLACE ":" ";" _c ${_c})
      list(GET _c 0 _name)
      list(GET _c 1 _deb)
      if(NOT ${_name}_FOUND)
        list(APPEND _missing "${_name} (Debian: ${_deb})")
      endif()
    endforeach()
  endif()
endif()
lpv_tracker_option(LPV_TRACKER_ROS
  "Build the ROS 1 nodes (needs catkin, the ROS packages and LPV_TRACKER_SIM)"
  ${LPV_TRACKER_IS_TOP_LEVEL} MISSING ${_missing})

lpv_tracker_option_wanted(LPV_TRACKER_TESTS ${LPV_TRACKER_IS_TOP_LEVEL} _want)
set(_missing)
if(_want)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    list(APPEND _missing "GoogleTest (Debian: libgtest-dev)")
  endif()
endif()
lpv_tracker_option(LPV_TRACKER_TESTS "Build the tests (needs GoogleTest)"
  ${LPV_TRACKER_IS_TOP_LEVEL} MISSING ${_missing})

lpv_tracker_option_wanted(LPV_TRACKER_BENCH ${LPV_TRACKER_IS_TOP_LEVEL} _want)
set(_missing)
if(_want)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    list(APPEND _missing "Google Benchmark (Debian: libbenchmark-dev)")
  endif()
endif()
lpv_tracker_option(LPV_TRACKER_BENCH "Build the benchmarks (needs Google Benchmark)"
  ${LPV_TRACKER_IS_TOP_LEVEL} MISSING ${_missing})

# Core only: nothing to look for.
lpv_tracker_option(LPV_TRACKER_EXAMPLES "Build the examples (core only)"
  ${LPV_TRACKER_IS_TOP_LEVEL})

lpv_tracker_option_wanted(LPV_TRACKER_FUZZ OFF _want)
set(_missing)
if(_want)
  if(NOT LPV_TRACKER_SIM)
    list(APPEND _missing "LPV_TRACKER_SIM=ON (the loaders)")
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    list(APPEND _missing "clang (Debian: clang; configure with -DCMAKE_CXX_COMPILER=clang++, as "
                         "scripts/fuzz.sh does)")
  else()
    include(CheckCXXSourceCompiles)
    set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
    set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer)
    check_cxx_source_compiles([[
      #include <cstddef>
      #include <cstdint>
      extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }]]
      LPV_TRACKER_HAVE_LIBFUZZER)
    unset(CMAKE_REQUIRED_FLAGS)
    unset(CMAKE_REQUIRED_LINK_OPTIONS)
    if(NOT LPV_TRACKER_HAVE_LIBFUZZER)
      list(APPEND _missing "libFuzzer (Debian: libclang-rt-14-dev)")
    endif()
  endif()
endif()
lpv_tracker_option(LPV_TRACKER_FUZZ
  "Build the libFuzzer harnesses of the loaders (clang only; scripts/fuzz.sh)" OFF
  MISSING ${_missing})

option(LPV_TRACKER_INSTALL "Install the libraries, headers, config and CMake package"
  ${LPV_TRACKER_IS_TOP_LEVEL})

if(LPV_TRACKER_SIM)
  add_subdirectory(src)
endif()
if(LPV_TRACKER_ROS)
  add_subdirectory(ros)
endif()
if(LPV_TRACKER_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(LPV_TRACKER_EXAMPLES)
  add_subdirectory(examples)
endif()
if(LPV_TRACKER_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LPV_TRACKER_BENCH)
  add_subdirectory(bench)
endif()

# Shared libraries (BUILD_SHARED_LIBS=ON): the installed apps (PREFIX/bin) and ROS nodes
# (PREFIX/lib/lpv_tracker) find them in PREFIX/lib wherever the prefix is.
if(TARGET lpv_tracker_io AND NOT DEFINED CMAKE_INSTALL_RPATH)
  get_target_property(_type lpv_tracker_io TYPE)
  if(_type STREQUAL "SHARED_LIBRARY")
    file(RELATIVE_PATH _rel ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
    file(RELATIVE_PATH _rel_node ${CMAKE_INSTALL_PREFIX}/lib/lpv_tracker ${CMAKE_INSTALL_FULL_LIBDIR})
    foreach(_t lpv_sim lpv_calibrate lpv_estimate)
      if(TARGET ${_t})
        set_target_properties(${_t} PROPERTIES INSTALL_RPATH "$ORIGIN/${_rel}")
      endif()
    endforeach()
    foreach(_t lpv_tracker_controller_node lpv_tracker_plant_node)
      if(TARGET ${_t})
        set_target_properties(${_t} PROPERTIES INSTALL_RPATH "$ORIGIN/${_rel_node}")
      endif()
    endforeach()
  endif()
endif()

get_property(LPV_TRACKER_COMPONENTS GLOBAL PROPERTY LPV_TRACKER_COMPONENTS)
list(JOIN LPV_TRACKER_COMPONENTS " " _components)
message(STATUS "lpv_tracker: SIM=${LPV_TRACKER_SIM} ROS=${LPV_TRACKER_ROS} "
               "CALIB=${LPV_TRACKER_CALIB} TESTS=${LPV_TRACKER_TESTS} "
               "BENCH=${LPV_TRACKER_BENCH} EXAMPLES=${LPV_TRACKER_EXAMPLES} "
               "FUZZ=${LPV_TRACKER_FUZZ}; components: core ${_components}")

# --- Install + CMake package config (find_package(lpv_tracker [COMPONENTS ...])) --------------
# The targets lpv_tracker::lpv_tracker (alias lpv_tracker::core) and lpv_tracker::COMPONENT for
# each compiled library built; the config finds what a static library's private dependencies
# need (cmake/lpv_trackerConfig.cmake.in).
if(LPV_TRACKER_INSTALL)
  get_property(_exported GLOBAL PROPERTY LPV_TRACKER_EXPORTED)
  # All of it is the install component lpv_tracker_library (alone: cmake --install BUILD
  # --component lpv_tracker_library); apps and ROS nodes are in the default one.
  set(_c COMPONENT lpv_tracker_library)
  install(TARGETS ${_exported} EXPORT lpv_trackerTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} ${_c}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ${_c}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} ${_c})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${_c})
  # The default gain files of lpv_tracker::wiring (src/sim/config_dir.cpp finds them here).
  install(DIRECTORY config/ DESTINATION ${LPV_TRACKER_INSTALL_CONFIG_DIR} ${_c})
  install(EXPORT lpv_trackerTargets NAMESPACE lpv_tracker::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpv_tracker ${_c})
  # Components whose library is static: a consumer links their private dependencies too.
  set(LPV_TRACKER_STATIC_COMPONENTS)
  foreach(_c ${LPV_TRACKER_COMPONENTS})
    get_target_property(_type lpv_tracker::${_c} TYPE)
    if(_type STREQUAL "STATIC_LIBRARY")
      list(APPEND LPV_TRACKER_STATIC_COMPONENTS ${_c})
    endif()
  endforeach()
  configure_package_config_file(cmake/lpv_trackerConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/lpv_trackerConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpv_tracker
    PATH_VARS LPV_TRACKER_INSTALL_CONFIG_DIR)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lpv_trackerConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lpv_trackerConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/lpv_trackerConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpv_tracker ${_c})
endif()
