# Installs the project into a scratch prefix, builds the consumer project against it (one
# program per exported target, COMPONENTS), installs its programs into the same prefix and runs
# them; then checks that COMPONENTS io needs no Ceres and that an unknown component fails,
# naming it.
#   cmake -DSOURCE_DIR=... -DBINARY_DIR=... -DWORK_DIR=... -DCOMPONENTS="io;wiring;..." -P run.cmake
cmake_minimum_required(VERSION 3.16)
file(REMOVE_RECURSE ${WORK_DIR})
unset(ENV{LPV_TRACKER_CONFIG_DIR})  # the installed lookup is what is tested
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix}
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "install failed")
endif()

execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install_consumer
                -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
                "-DCOMPONENTS=${COMPONENTS}" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer failed (components: ${COMPONENTS})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build --parallel 2
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --install ${WORK_DIR}/build --prefix ${prefix}
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "installing the consumer failed")
endif()

set(programs ${WORK_DIR}/build/consumer ${WORK_DIR}/build/consumer_core)
foreach(c IN LISTS COMPONENTS)
  list(APPEND programs ${prefix}/bin/consumer_${c})
endforeach()
foreach(p IN LISTS programs)
  execute_process(COMMAND ${p} WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${p}: ${out}${err}")
  if(rc)
    message(FATAL_ERROR "${p} returned ${rc}")
  endif()
endforeach()

# COMPONENTS io needs yaml-cpp, not Ceres (the dependencies of the components asked for only).
if("io" IN_LIST COMPONENTS)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install_consumer
                  -B ${WORK_DIR}/build_io -DCMAKE_PREFIX_PATH=${prefix} -DCOMPONENTS=io
                  -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=TRUE
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "find_package(lpv_tracker COMPONENTS io) without Ceres failed:\n${err}")
  endif()
endif()

# find_package(lpv_tracker COMPONENTS no_such_part) fails, naming the part and the components.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install_consumer
                -B ${WORK_DIR}/build_bad -DCMAKE_PREFIX_PATH=${prefix} -DCOMPONENTS=no_such_part
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc OR NOT err MATCHES "lpv_tracker has no component 'no_such_part'")
  message(FATAL_ERROR "an unknown component was not refused by name (rc ${rc}):\n${err}")
endif()
if(err MATCHES "cmake_policy")  # the refusal alone, without errors of the config file's own
  message(FATAL_ERROR "refusing an unknown component broke the policy stack:\n${err}")
endif()
