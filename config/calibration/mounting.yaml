# IMU mounting (lpv_calibrate --fit mounting): the estimators take every sample into
# the body's axes, f_b = R_bs f, w_b = R_bs (w - gyro_bias) (lpv_sim --calibration).
mounting:
  offsets: [0.00892728806, 0.0351193689, -0.01929685661]  # roll, pitch, yaw of the IMU on the body [rad]
  gyro_bias: [0.003960910767, 0.01626104619, -0.00310440846]  # IMU axes [rad/s]
  standard_errors:  # one sigma, ceres::Covariance / least squares
    offsets: [0.0002380797033, 0.0001930061895, 0.001785839569]  # [rad]
    gyro_bias: [0.0005226278328, 0.0005213446701, 0.0005212445098]  # [rad/s]
  fit:
    gravity: 9.810366416  # fitted |g| [m/s^2]
    accel_chi_square: 7.637502731
    accel_dof: 7
    accel_chi_square_bound: 18.47530691
    gyro_chi_square: 3.664715842
    gyro_dof: 9
    gyro_chi_square_bound: 21.66599433
    confidence: 0.99  # of the chi-square bounds
    consistent: true
    identified: true
    windows: 4
source:
  recording: "out/mount/imu.csv"
  tool: "lpv_calibrate --fit mounting"
