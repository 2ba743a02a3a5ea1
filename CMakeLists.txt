cmake_minimum_required(VERSION 3.16)
project(lpv_tracker VERSION 0.1.0 LANGUAGES CXX)

# Trajectory tracking for differential-drive robots on slopes: LPV gain-scheduled control,
# tilt compensation and pitch fusion. See README.md and docs/design.md.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# --- The header-only core: Eigen + std only ---------------------------------------------------
add_library(lpv_tracker INTERFACE)
add_library(lpv_tracker::lpv_tracker ALIAS lpv_tracker)
target_include_directories(lpv_tracker INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lpv_tracker INTERFACE Eigen3::Eigen)
target_compile_features(lpv_tracker INTERFACE cxx_std_17)

# --- Optional parts, ON when their dependencies are found -------------------------------------
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ODE QUIET IMPORTED_TARGET ode)
endif()
find_package(yaml-cpp QUIET)
find_package(CLI11 QUIET)
set(_sim_default OFF)
if(ODE_FOUND AND yaml-cpp_FOUND)
  set(_sim_default ON)
endif()
option(LPV_TRACKER_SIM "Build the ODE plant, loaders and apps (needs ODE, yaml-cpp)" ${_sim_default})

# catkin is only looked for when the ROS layer exists and was not switched off with
# -DLPV_TRACKER_ROS=OFF (its config runs Python and needs Debian's python3: docs/design.md
# section 7).
set(_ros_default OFF)
set(_ros_off_by_user OFF)
if(DEFINED LPV_TRACKER_ROS AND NOT LPV_TRACKER_ROS)
  set(_ros_off_by_user ON)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ros/CMakeLists.txt AND LPV_TRACKER_SIM
   AND NOT _ros_off_by_user)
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
  find_package(catkin QUIET COMPONENTS roscpp)
  set(BUILD_SHARED_LIBS "${_LPV_SHARED_LIBS}")
  if(catkin_FOUND)
    set(_ros_default ON)
  endif()
endif()
option(LPV_TRACKER_ROS "Build the ROS 1 nodes (needs catkin, roscpp, and LPV_TRACKER_SIM)" ${_ros_default})

option(LPV_TRACKER_TESTS "Build the tests (needs GoogleTest)" ON)
option(LPV_TRACKER_EXAMPLES "Build the examples (core only)" ON)
option(LPV_TRACKER_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
option(LPV_TRACKER_FUZZ "Build the libFuzzer harnesses of the loaders (clang only; scripts/fuzz.sh)" OFF)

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
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks disabled")
  endif()
endif()

message(STATUS "lpv_tracker: SIM=${LPV_TRACKER_SIM} ROS=${LPV_TRACKER_ROS}")

# --- Install + CMake package config (find_package(lpv_tracker)) --------------------------------
install(TARGETS lpv_tracker EXPORT lpv_trackerTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lpv_tracker/config)
install(EXPORT lpv_trackerTargets NAMESPACE lpv_tracker::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpv_tracker)
configure_package_config_file(cmake/lpv_trackerConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lpv_trackerConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpv_tracker)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lpv_trackerConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lpv_trackerConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/lpv_trackerConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpv_tracker)
