# Library example: closed-loop kinematic comparison of the three controllers on a sloped
# reference (eq. (5) plant, simulated IMU, Kalman pitch fusion). Prints a metrics table.
add_executable(kinematic_demo kinematic_demo.cpp)
target_link_libraries(kinematic_demo PRIVATE lpv_tracker::lpv_tracker lpv_tracker_warnings)
