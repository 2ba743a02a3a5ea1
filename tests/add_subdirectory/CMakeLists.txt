# A parent project that adds the lpv_tracker source tree with add_subdirectory (run.cmake): the
# subproject builds none of its tests, benchmarks, examples, fuzzers or ROS layer, leaves the
# parent's settings alone and its libraries are linked by their namespaced names.
cmake_minimum_required(VERSION 3.16)
project(lpv_tracker_parent LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_EXTENSIONS ON)  # the parent's choice (lpv_tracker's own top level says OFF)
set(_parent_flags "${CMAKE_CXX_FLAGS}")

add_subdirectory(${LPV_TRACKER_SOURCE_DIR} lpv_tracker)

if(NOT "${CMAKE_BUILD_TYPE}" STREQUAL "")
  message(FATAL_ERROR "lpv_tracker set the parent's CMAKE_BUILD_TYPE to '${CMAKE_BUILD_TYPE}'")
endif()
if(NOT "${CMAKE_CXX_FLAGS}" STREQUAL "${_parent_flags}")
  message(FATAL_ERROR "lpv_tracker changed CMAKE_CXX_FLAGS to '${CMAKE_CXX_FLAGS}'")
endif()
get_target_property(_ext lpv_tracker_io CXX_EXTENSIONS)
if(NOT _ext)
  message(FATAL_ERROR "lpv_tracker::io does not follow the parent's CMAKE_CXX_EXTENSIONS")
endif()
foreach(_t lpv_unit_tests lpv_io_tests lpv_tracker_bench kinematic_demo fuzz_gain_file
           lpv_tracker_controller_node)
  if(TARGET ${_t})
    message(FATAL_ERROR "lpv_tracker defined ${_t} as a subproject")
  endif()
endforeach()
if(DEFINED CACHE{catkin_DIR})
  message(FATAL_ERROR "lpv_tracker looked for catkin as a subproject (ROS is OFF by default)")
endif()
foreach(_t lpv_tracker::lpv_tracker lpv_tracker::core lpv_tracker::io lpv_tracker::wiring
           lpv_tracker::node lpv_tracker::sim)
  if(NOT TARGET ${_t})
    message(FATAL_ERROR "no target ${_t}")
  endif()
endforeach()

add_executable(parent main.cpp)
target_link_libraries(parent PRIVATE lpv_tracker::core lpv_tracker::io)
target_compile_definitions(parent PRIVATE
  LPV_TRACKER_CONFIG="${LPV_TRACKER_SOURCE_DIR}/config")
