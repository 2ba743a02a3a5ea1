# Command-line apps.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(lpv_tracker_app_support STATIC atomic_file.cpp)
target_include_directories(lpv_tracker_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(lpv_tracker_app_support PRIVATE -Wall -Wextra)

if(TARGET lpv_tracker_sim)
  add_executable(lpv_sim lpv_sim.cpp)
  target_link_libraries(lpv_sim PRIVATE lpv_tracker_sim lpv_tracker_app_support CLI11::CLI11
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(lpv_sim PRIVATE
    LPV_TRACKER_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_compile_options(lpv_sim PRIVATE -Wall -Wextra)
  install(TARGETS lpv_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(TARGET lpv_tracker_calibration)
  add_executable(lpv_calibrate lpv_calibrate.cpp)
  target_link_libraries(lpv_calibrate PRIVATE lpv_tracker_calibration lpv_tracker_app_support
                        CLI11::CLI11)
  target_compile_options(lpv_calibrate PRIVATE -Wall -Wextra)
  install(TARGETS lpv_calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
