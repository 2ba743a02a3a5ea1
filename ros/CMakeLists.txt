# ROS 1 layer: the nodes lpv_tracker_controller and lpv_tracker_plant, the TrackingStatus,
# PlantTruth and RecordingSummary messages, launch files and the real-roscore tests (label ros).
# Works from the plain top-level CMake (docs/design.md section 7: executables land in
# <build>/devel/lib/lpv_tracker/, `source <build>/devel/setup.bash` for rosrun/roslaunch) and
# inside a catkin workspace through the top-level package.xml.
find_package(catkin REQUIRED COMPONENTS
  roscpp rosbag tf2 tf2_ros tf2_msgs std_msgs geometry_msgs nav_msgs sensor_msgs diagnostic_msgs
  diagnostic_updater rosgraph_msgs message_generation actionlib actionlib_msgs
  dynamic_reconfigure visualization_msgs)

# The package manifest sits at the project root, not in ros/.
catkin_package_xml(DIRECTORY ${PROJECT_SOURCE_DIR})

add_message_files(DIRECTORY msg FILES TrackingStatus.msg PlantTruth.msg RecordingSummary.msg)
add_action_files(DIRECTORY action FILES FollowPath.action)
generate_messages(DEPENDENCIES std_msgs actionlib_msgs nav_msgs geometry_msgs)
# The controller's runtime tuning (~tuning: limits, Kalman q and R, tilt mode; docs/ros.md).
generate_dynamic_reconfigure_options(${CMAKE_CURRENT_SOURCE_DIR}/cfg/Controller.cfg)

# catkin_package() installs ${CMAKE_CURRENT_SOURCE_DIR}/package.xml: point it at the root's.
set(_lpv_ros_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(CMAKE_CURRENT_SOURCE_DIR ${PROJECT_SOURCE_DIR})
catkin_package(
  CATKIN_DEPENDS roscpp tf2 tf2_ros tf2_msgs std_msgs geometry_msgs nav_msgs sensor_msgs
                 diagnostic_msgs diagnostic_updater rosgraph_msgs message_runtime actionlib
                 actionlib_msgs dynamic_reconfigure visualization_msgs)
set(CMAKE_CURRENT_SOURCE_DIR ${_lpv_ros_dir})

# Launch files refer to $(find lpv_tracker)/ros/... and $(find lpv_tracker)/config/...: the
# source tree in the plain build (devel/setup.bash puts PROJECT_SOURCE_DIR on
# ROS_PACKAGE_PATH), share/lpv_tracker/ once installed (config/ is installed there by the
# top-level CMakeLists.txt).

function(lpv_ros_node target output)
  add_executable(${target} ${ARGN})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output}
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  target_include_directories(${target} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${target} PRIVATE ${catkin_LIBRARIES})
  add_dependencies(${target} ${PROJECT_NAME}_generate_messages)  # C++, and Python for rostopic
  target_link_libraries(${target} PRIVATE lpv_tracker_warnings)
  install(TARGETS ${target} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endfunction()

lpv_ros_node(lpv_tracker_controller_node lpv_tracker_controller src/controller_node.cpp)
target_link_libraries(lpv_tracker_controller_node PRIVATE lpv_tracker::node)
add_dependencies(lpv_tracker_controller_node ${PROJECT_NAME}_gencfg)  # ControllerConfig.h

find_package(nlohmann_json 3 REQUIRED)
lpv_ros_node(lpv_tracker_plant_node lpv_tracker_plant src/plant_node.cpp)
target_link_libraries(lpv_tracker_plant_node PRIVATE lpv_tracker::sim lpv_tracker_app_support
                      nlohmann_json::nlohmann_json)

# Python programs next to the nodes (rosrun lpv_tracker NAME), with the shebang
# #!/usr/bin/python3 (Debian's Python, which has rospy and rosbag): the rviz helper of
# sim.launch (rviz:=true), the FollowPath example client and the bag tools
# bag_metrics.py and bag_to_imu_csv.py, whose modules go into the workspace's Python path as
# the package lpv_tracker_tools (only those they import: the other tools need the venv and the
# source checkout, docs/tools.md).
catkin_install_python(PROGRAMS scripts/terrain_markers.py scripts/follow_path_client.py
                      ${PROJECT_SOURCE_DIR}/tools/bag_metrics.py
                      ${PROJECT_SOURCE_DIR}/tools/bag_to_imu_csv.py
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
set(_lpv_bag_tool_modules __init__ atomic_file bag_metrics bag_to_imu_csv bounded_file cli
    metrics_file project)
list(TRANSFORM _lpv_bag_tool_modules PREPEND ${PROJECT_SOURCE_DIR}/tools/lpv_tracker_tools/)
list(TRANSFORM _lpv_bag_tool_modules APPEND .py)
install(FILES ${_lpv_bag_tool_modules}
        DESTINATION ${CATKIN_GLOBAL_PYTHON_DESTINATION}/lpv_tracker_tools)

# Into share/lpv_tracker/ros (launch files use $(find lpv_tracker)/ros/...), except into a
# prefix inside the source tree (tests/install_consumer's): `roslaunch lpv_tracker sim.launch`
# searches the whole package directory and would find two copies.
install(CODE "
  if(CMAKE_INSTALL_PREFIX MATCHES \"^${PROJECT_SOURCE_DIR}/\")
    message(STATUS \"lpv_tracker: launch/rviz/urdf not installed into a prefix in the source tree\")
  else()
    file(INSTALL DESTINATION \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/share/lpv_tracker/ros\"
         TYPE DIRECTORY FILES \"${CMAKE_CURRENT_SOURCE_DIR}/launch\" \"${CMAKE_CURRENT_SOURCE_DIR}/rviz\"
         \"${CMAKE_CURRENT_SOURCE_DIR}/urdf\")
  endif()")

# --- Tests with a real master (ctest label ros) -------------------------------------------
if(LPV_TRACKER_TESTS)
  set(_ros_test_dir ${PROJECT_SOURCE_DIR}/tests/ros)
  file(GLOB _ros_tests CONFIGURE_DEPENDS ${_ros_test_dir}/test_*.py)
  foreach(_t ${_ros_tests})
    get_filename_component(_name ${_t} NAME_WE)
    add_test(NAME ros_${_name}
      COMMAND /usr/bin/python3 ${_t} --devel ${CATKIN_DEVEL_PREFIX}
              --source ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/test_${_name})
    set_tests_properties(ros_${_name} PROPERTIES LABELS ros TIMEOUT 120 RUN_SERIAL TRUE
      ENVIRONMENT "PATH=/usr/bin:$ENV{PATH}")
  endforeach()
endif()
