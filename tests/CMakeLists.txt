# One GoogleTest executable per folder; every test_*.cpp in the folder is part of it.
# ctest labels: unit (core + loaders), sim (ODE plant, lpv_sim), ros (real roscore).
find_package(GTest REQUIRED)
include(GoogleTest)

# lpv_add_test_folder(NAME LABEL DIR LIBS...)
function(lpv_add_test_folder name label dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT _srcs)
    return()
  endif()
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE lpv_tracker::lpv_tracker GTest::gtest GTest::gtest_main
                        ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    LPV_TRACKER_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LPV_TRACKER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

lpv_add_test_folder(lpv_unit_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit)
if(TARGET lpv_tracker_io)
  lpv_add_test_folder(lpv_io_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/io lpv_tracker_io)
endif()
if(TARGET lpv_tracker_node)
  # The ROS-free controller core of the ROS controller node and its path reference.
  lpv_add_test_folder(lpv_node_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/node lpv_tracker_node)
endif()
if(TARGET lpv_tracker_sim)
  lpv_add_test_folder(lpv_sim_tests sim ${CMAKE_CURRENT_SOURCE_DIR}/sim lpv_tracker_sim)
endif()
if(TARGET lpv_tracker_calibration AND TARGET lpv_tracker_sim)
  # Calibration maths, recordings and the CLI (unit); recordings made on the ODE plant (sim).
  lpv_add_test_folder(lpv_calibration_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/calibration
                      lpv_tracker_calibration lpv_tracker_sim)
  add_dependencies(lpv_calibration_tests lpv_calibrate)  # test_cli.cpp runs it
  lpv_add_test_folder(lpv_calibration_sim_tests sim ${CMAKE_CURRENT_SOURCE_DIR}/calibration_sim
                      lpv_tracker_calibration lpv_tracker_sim)
endif()

# A tiny consumer project built against the installed package (find_package(lpv_tracker)).
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS unit TIMEOUT 300)
