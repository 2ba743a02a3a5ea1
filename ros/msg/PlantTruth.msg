# Ground truth of lpv_tracker_plant at one control instant (what a simulator knows and a robot
# does not), for metrics from a bag. header.stamp = the odom stamp of the same instant.
Header header

float64 pitch          # theta, positive nose up / climbing [rad]
float64 roll           # [rad]
float64 yaw            # psi [rad]
float64 ground_speed   # horizontal velocity along the heading [m/s]
float64 gyro_bias      # true pitch-axis gyro bias, paper sign (= -FLU y bias) [rad/s]
float64 wheel_left_target    # wheel speed targets applied for the next period [rad/s]
float64 wheel_right_target
bool push_active       # a scenario disturbance acted during the last control period
uint64 physics_steps
# imu/data_raw messages published so far, those of this instant included (they are published
# before this message), and the stamp of the newest one (zero before the first): the
# controller's sync_imu waits until it has received that sample.
uint64 imu_samples
time imu_stamp
