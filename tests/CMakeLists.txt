# One GoogleTest executable per folder; every test_*.cpp in the folder is part of it.
# ctest labels: unit (core + loaders), sim (ODE plant, lpv_sim), ros (real roscore).
# GoogleTest is found by the top-level CMakeLists.txt (LPV_TRACKER_TESTS).
include(GoogleTest)

# lpv_add_test_folder(NAME LABEL DIR LIBS...)
function(lpv_add_test_folder name label dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT _srcs)
    return()
  endif()
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE lpv_tracker::lpv_tracker GTest::gtest GTest::gtest_main
                        lpv_tracker_warnings ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    LPV_TRACKER_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LPV_TRACKER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

lpv_add_test_folder(lpv_unit_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit)
if(TARGET lpv_tracker::io)
  lpv_add_test_folder(lpv_io_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/io lpv_tracker::io)
endif()
if(TARGET lpv_tracker::node)
  # The ROS-free controller core of the ROS controller node and its path reference.
  lpv_add_test_folder(lpv_node_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/node lpv_tracker::node)
endif()
if(TARGET lpv_tracker::sim)
  lpv_add_test_folder(lpv_sim_tests sim ${CMAKE_CURRENT_SOURCE_DIR}/sim lpv_tracker::sim)
endif()
if(TARGET lpv_tracker::calibration AND TARGET lpv_tracker::sim)
  # Calibration maths, recordings and the CLI (unit); recordings made on the ODE plant (sim).
  lpv_add_test_folder(lpv_calibration_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/calibration
                      lpv_tracker::calibration lpv_tracker::sim)
  add_dependencies(lpv_calibration_tests lpv_calibrate)  # test_cli.cpp runs it
  lpv_add_test_folder(lpv_calibration_sim_tests sim ${CMAKE_CURRENT_SOURCE_DIR}/calibration_sim
                      lpv_tracker::calibration lpv_tracker::sim)
endif()
if(TARGET lpv_tracker_app_support)
  # The apps' support code: metrics.json's number rule, outputs published as one set.
  lpv_add_test_folder(lpv_app_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/apps lpv_tracker_app_support)
endif()
if(TARGET lpv_tracker_app_trace)
  # lpv_sim's streamed trace against the in-memory writer on a short closed-loop run.
  lpv_add_test_folder(lpv_app_sim_tests sim ${CMAKE_CURRENT_SOURCE_DIR}/apps_sim
                      lpv_tracker_app_trace)
endif()

# A consumer project built against the installed package (find_package(lpv_tracker)): one
# program per library of src/ (a library that is not exported, or has no consumer program in
# tests/install_consumer/, fails it), each linking lpv_tracker::NAME alone.
if(LPV_TRACKER_INSTALL)
  set(_lpv_components)
  if(LPV_TRACKER_SIM)
    get_property(_lpv_src_targets DIRECTORY ${PROJECT_SOURCE_DIR}/src PROPERTY BUILDSYSTEM_TARGETS)
    foreach(_t IN LISTS _lpv_src_targets)
      get_target_property(_type ${_t} TYPE)
      if(_type MATCHES "^(STATIC|SHARED)_LIBRARY$" AND _t MATCHES "^lpv_tracker_(.+)$")
        list(APPEND _lpv_components ${CMAKE_MATCH_1})
      endif()
    endforeach()
  endif()
  add_test(NAME install_consumer
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
            "-DCOMPONENTS=${_lpv_components}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
  set_tests_properties(install_consumer PROPERTIES LABELS unit TIMEOUT 1200)
endif()

# The options against missing packages, configure only (tests/cmake_options/run.cmake).
add_test(NAME cmake_options
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cmake_options "-DGENERATOR=${CMAKE_GENERATOR}"
          -DCXX_COMPILER_ID=${CMAKE_CXX_COMPILER_ID}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_options/run.cmake)
set_tests_properties(cmake_options PROPERTIES LABELS unit TIMEOUT 600)

# A parent project adding this source tree with add_subdirectory (tests/add_subdirectory/).
if(LPV_TRACKER_SIM)
  add_test(NAME add_subdirectory_consumer
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/add_subdirectory "-DGENERATOR=${CMAKE_GENERATOR}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/add_subdirectory/run.cmake)
  set_tests_properties(add_subdirectory_consumer PROPERTIES LABELS unit TIMEOUT 1200)
endif()

# The ROS package as a user installs it: built in a catkin workspace from a copy of this source
# tree (catkin_make_isolated --install), the copy deleted, sim.launch and the installed tools run
# from the install space (tests/packaging/test_install_space.py; a build of its own: minutes).
# The workspace is outside the source tree (one per build tree, kept for incremental rebuilds):
# in a devel space roslaunch searches the whole source tree for `lpv_tracker sim.launch` and
# would find the install space's copy too.
if(LPV_TRACKER_ROS)
  string(MD5 _lpv_build_hash "${CMAKE_BINARY_DIR}")
  set(_lpv_tmp /tmp)
  if(DEFINED ENV{TMPDIR})
    set(_lpv_tmp $ENV{TMPDIR})
  endif()
  add_test(NAME packaging_install_space
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/packaging/test_install_space.py
            --source ${PROJECT_SOURCE_DIR}
            --work ${_lpv_tmp}/lpv_tracker_install_space_${_lpv_build_hash})
  set_tests_properties(packaging_install_space PROPERTIES LABELS "ros;packaging" TIMEOUT 1800
    RUN_SERIAL TRUE ENVIRONMENT "PATH=/usr/bin:$ENV{PATH}")
endif()
