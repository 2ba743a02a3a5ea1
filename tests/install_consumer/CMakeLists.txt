cmake_minimum_required(VERSION 3.16)
project(lpv_tracker_consumer LANGUAGES CXX)
# A project using the installed package (run.cmake): the README's library example on the core,
# and one program per compiled library, COMPONENT.cpp linking lpv_tracker::COMPONENT alone and
# installed into PREFIX/bin next to the library (wiring.cpp finds the installed gain files from
# there). COMPONENTS: every library the tested build made (tests/CMakeLists.txt).
set(COMPONENTS "" CACHE STRING "lpv_tracker components to link and run, besides the core")
find_package(lpv_tracker REQUIRED COMPONENTS core ${COMPONENTS})
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib")  # a shared lpv_tracker (BUILD_SHARED_LIBS=ON)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lpv_tracker::lpv_tracker)
add_executable(consumer_core main.cpp)
target_link_libraries(consumer_core PRIVATE lpv_tracker::core)

foreach(_c IN LISTS COMPONENTS)
  add_executable(consumer_${_c} ${_c}.cpp)
  target_link_libraries(consumer_${_c} PRIVATE lpv_tracker::${_c})
  target_compile_definitions(consumer_${_c} PRIVATE
    LPV_TRACKER_CONFIG_DIR_INSTALLED="${lpv_tracker_CONFIG_DIR}")
  install(TARGETS consumer_${_c} RUNTIME DESTINATION bin)
endforeach()
