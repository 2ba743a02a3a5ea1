# Compiled parts. Their public headers live in include/lpv_tracker/{io,sim,node,calibration} and
# never include yaml-cpp, ODE or Ceres headers themselves. Each is a component of the package:
# target lpv_tracker::COMPONENT in the build and once installed (lpv_tracker_library()).

# lpv_tracker::io: strict YAML loaders (gains, robot, scenario, calibration).
file(GLOB _io_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(lpv_tracker_io ${_io_srcs})
target_link_libraries(lpv_tracker_io PUBLIC lpv_tracker::lpv_tracker PRIVATE yaml-cpp)
lpv_tracker_library(lpv_tracker_io io)

# lpv_tracker::wiring: the controller side of the wiring layer
# (include/lpv_tracker/sim/wiring.hpp): names parsed into enums, gain files and their defaults,
# controller and estimators. No ODE, so that the ROS controller node does not depend on the
# plant. The default gain files are found by config_dir.cpp: next to an installed copy (the
# relative paths below, from where a library, an app or a ROS node is installed), else in this
# source tree (build tree: tests and apps use it), else in the configured install prefix.
set(_config ${CMAKE_INSTALL_PREFIX}/${LPV_TRACKER_INSTALL_CONFIG_DIR})
file(RELATIVE_PATH _from_lib ${CMAKE_INSTALL_FULL_LIBDIR} ${_config})
file(RELATIVE_PATH _from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${_config})
file(RELATIVE_PATH _from_node ${CMAKE_INSTALL_PREFIX}/lib/lpv_tracker ${_config})
add_library(lpv_tracker_wiring ${CMAKE_CURRENT_SOURCE_DIR}/sim/wiring.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/sim/config_dir.cpp)
target_link_libraries(lpv_tracker_wiring PUBLIC lpv_tracker::io PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(lpv_tracker_wiring PRIVATE
  LPV_TRACKER_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  LPV_TRACKER_INSTALLED_CONFIG_DIR="${_config}"
  LPV_TRACKER_CONFIG_FROM_LIBDIR="${_from_lib}"
  LPV_TRACKER_CONFIG_FROM_BINDIR="${_from_bin}"
  LPV_TRACKER_CONFIG_FROM_NODEDIR="${_from_node}")
lpv_tracker_library(lpv_tracker_wiring wiring)

# lpv_tracker::node: the ROS-free controller core of lpv_tracker_controller
# (include/lpv_tracker/node/controller_core.hpp).
file(GLOB _node_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/node/*.cpp)
add_library(lpv_tracker_node ${_node_srcs})
target_link_libraries(lpv_tracker_node PUBLIC lpv_tracker::wiring)
lpv_tracker_library(lpv_tracker_node node)

# lpv_tracker::sim: the ODE rigid-body robot, terrain and IMU models, the closed loop (plant +
# IMU + estimators + controller), its metrics and the plant side of the wiring layer
# (include/lpv_tracker/sim/plant_rig.hpp).
file(GLOB _sim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
list(REMOVE_ITEM _sim_srcs ${CMAKE_CURRENT_SOURCE_DIR}/sim/wiring.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/sim/config_dir.cpp)
add_library(lpv_tracker_sim ${_sim_srcs})
target_link_libraries(lpv_tracker_sim PUBLIC lpv_tracker::io lpv_tracker::wiring
                      PRIVATE PkgConfig::ODE)
lpv_tracker_library(lpv_tracker_sim sim)

# lpv_tracker::calibration: pitch-filter calibration with Ceres (lpv_calibrate).
if(LPV_TRACKER_CALIB)
  file(GLOB _calib_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/calibration/*.cpp)
  add_library(lpv_tracker_calibration ${_calib_srcs})
  target_link_libraries(lpv_tracker_calibration PUBLIC lpv_tracker::io PRIVATE Ceres::ceres)
  lpv_tracker_library(lpv_tracker_calibration calibration)
endif()

add_subdirectory(apps)
