# Configures tests/add_subdirectory (a parent project adding this source tree), builds its
# program (lpv_tracker::core and ::io only) and runs it.
#   cmake -DSOURCE_DIR=... -DWORK_DIR=... -DGENERATOR=... -P run.cmake
cmake_minimum_required(VERSION 3.16)
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/add_subdirectory -B ${WORK_DIR}
                -G ${GENERATOR} -DLPV_TRACKER_SOURCE_DIR=${SOURCE_DIR} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the parent project failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} --target parent --parallel 2
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the parent project failed")
endif()
execute_process(COMMAND ${WORK_DIR}/parent RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(rc)
  message(FATAL_ERROR "the parent's program returned ${rc}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
