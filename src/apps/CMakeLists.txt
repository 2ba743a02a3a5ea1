# Command-line apps. CLI11 and nlohmann_json are found by the top-level CMakeLists.txt (part of
# LPV_TRACKER_SIM's dependencies).

add_library(lpv_tracker_app_support STATIC atomic_file.cpp metrics_json.cpp output_set.cpp)
target_include_directories(lpv_tracker_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lpv_tracker_app_support PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(lpv_tracker_app_support PRIVATE $<BUILD_INTERFACE:lpv_tracker_warnings>)

# lpv_sim's trace.csv and imu.csv, formatted and written by a writer thread (trace_writer.hpp).
find_package(Threads REQUIRED)
add_library(lpv_tracker_app_trace STATIC trace_writer.cpp)
target_link_libraries(lpv_tracker_app_trace PUBLIC lpv_tracker::sim lpv_tracker_app_support
                      Threads::Threads PRIVATE $<BUILD_INTERFACE:lpv_tracker_warnings>)

add_executable(lpv_sim lpv_sim.cpp)
target_link_libraries(lpv_sim PRIVATE lpv_tracker::sim lpv_tracker_app_trace CLI11::CLI11
                      nlohmann_json::nlohmann_json lpv_tracker_warnings)
if(LPV_TRACKER_INSTALL)
  install(TARGETS lpv_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(TARGET lpv_tracker::calibration)
  add_executable(lpv_calibrate lpv_calibrate.cpp)
  target_link_libraries(lpv_calibrate PRIVATE lpv_tracker::calibration lpv_tracker_app_support
                        CLI11::CLI11 lpv_tracker_warnings)
  if(LPV_TRACKER_INSTALL)
    install(TARGETS lpv_calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()

# lpv_estimate reads imu.csv with the calibration library's reader (read_imu_csv) and builds its
# estimators through the wiring layer.
if(TARGET lpv_tracker::calibration)
  add_executable(lpv_estimate lpv_estimate.cpp)
  target_link_libraries(lpv_estimate PRIVATE lpv_tracker::calibration lpv_tracker::wiring
                        lpv_tracker_app_support CLI11::CLI11 nlohmann_json::nlohmann_json
                        lpv_tracker_warnings)
  if(LPV_TRACKER_INSTALL)
    install(TARGETS lpv_estimate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()
