# Compiled parts. Their public headers live in include/lpv_tracker/io and include/lpv_tracker/sim
# and never include yaml-cpp or ODE headers themselves.

# lpv_tracker_io: strict YAML loaders (gains, robot, scenario, calibration).
file(GLOB _io_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
if(_io_srcs)
  add_library(lpv_tracker_io ${_io_srcs})
  target_link_libraries(lpv_tracker_io PUBLIC lpv_tracker::lpv_tracker PRIVATE yaml-cpp)
  target_compile_options(lpv_tracker_io PRIVATE -Wall -Wextra)
endif()

# lpv_tracker_wiring: the controller side of the wiring layer (include/lpv_tracker/sim/wiring.hpp):
# names parsed into enums, gain files and their defaults, controller and estimators. No ODE, so
# that the ROS controller node does not depend on the plant.
if(TARGET lpv_tracker_io)
  add_library(lpv_tracker_wiring ${CMAKE_CURRENT_SOURCE_DIR}/sim/wiring.cpp)
  target_link_libraries(lpv_tracker_wiring PUBLIC lpv_tracker_io)
  target_compile_definitions(lpv_tracker_wiring PRIVATE
    LPV_TRACKER_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_compile_options(lpv_tracker_wiring PRIVATE -Wall -Wextra)
endif()

# lpv_tracker_node: the ROS-free controller core of lpv_tracker_controller
# (include/lpv_tracker/node/controller_core.hpp).
file(GLOB _node_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/node/*.cpp)
if(_node_srcs AND TARGET lpv_tracker_wiring)
  add_library(lpv_tracker_node ${_node_srcs})
  target_link_libraries(lpv_tracker_node PUBLIC lpv_tracker_wiring)
  target_compile_options(lpv_tracker_node PRIVATE -Wall -Wextra)
endif()

# lpv_tracker_sim: the ODE rigid-body robot, terrain and IMU models, the closed loop (plant + IMU
# + estimators + controller), its metrics and the plant side of the wiring layer
# (include/lpv_tracker/sim/plant_rig.hpp).
file(GLOB _sim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
list(REMOVE_ITEM _sim_srcs ${CMAKE_CURRENT_SOURCE_DIR}/sim/wiring.cpp)
if(_sim_srcs AND TARGET lpv_tracker_wiring)
  add_library(lpv_tracker_sim ${_sim_srcs})
  target_link_libraries(lpv_tracker_sim PUBLIC lpv_tracker_io lpv_tracker_wiring
                        PRIVATE PkgConfig::ODE)
  target_compile_options(lpv_tracker_sim PRIVATE -Wall -Wextra)
endif()

# lpv_tracker_calibration: pitch-filter calibration with Ceres (lpv_calibrate); ON when Ceres is found.
find_package(Ceres QUIET)
option(LPV_TRACKER_CALIB "Build the pitch-filter calibration (needs Ceres)" ${Ceres_FOUND})
file(GLOB _calib_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/calibration/*.cpp)
if(_calib_srcs AND LPV_TRACKER_CALIB AND Ceres_FOUND AND TARGET lpv_tracker_io)
  add_library(lpv_tracker_calibration ${_calib_srcs})
  target_link_libraries(lpv_tracker_calibration PUBLIC lpv_tracker_io PRIVATE Ceres::ceres)
  target_compile_options(lpv_tracker_calibration PRIVATE -Wall -Wextra)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
endif()
