// IMU model (see imu_model.hpp for the maths).
#include "lpv_tracker/sim/imu_model.hpp"

#include "lpv_tracker/imu_mounting.hpp"

namespace lpv_tracker {
namespace sim {

ImuModel::ImuModel(const ImuParams& params, const Eigen::Vector3d& gravity_world,
                   std::uint64_t seed)
    : params_(params),
      gravity_(gravity_world),
      rng_(seed),
      bias_(params.gyro_bias),
      fault_rng_(seed ^ 0xD1B54A32D192ED03ull),
      fault_done_(params.faults.size(), false) {
  params_.validate();
  if (!gravity_.allFinite())
    throw std::invalid_argument("ImuModel: gravity must be finite [m/s^2]");
  period_ = 1.0 / params_.rate_hz;
  sensor_from_body_ = imu_mounting_rotation(params_.mounting(0), params_.mounting(1),
                                            params_.mounting(2))
                          .transpose();
}

Eigen::Vector3d ImuModel::mount_velocity(const PlantState& s) const noexcept {
  return s.velocity_world + s.angular_velocity_world.cross(s.rotation * params_.position);
}

void ImuModel::on_physics_step(const PlantState& before, const PlantState& after,
                               double dt) noexcept {
  if (!(dt > 0.0)) return;
  const Eigen::Vector3d a = (mount_velocity(after) - mount_velocity(before)) / dt;
  sum_force_ += dt * (after.rotation.transpose() * (a - gravity_));
  sum_rate_ += dt * after.angular_velocity_body;
  sum_time_ += dt;
  // Emit when the period is complete (tolerance: physics_dt need not divide the period).
  if (sum_time_ >= period_ - 1e-9 * period_) emit(after);
}

void ImuModel::emit(const PlantState& after) noexcept {
  StampedImuSample s;
  s.time = after.time;
  s.truth.specific_force = sensor_from_body_ * (sum_force_ / sum_time_);  // f_s = R_bs^T f
  s.truth.angular_rate = sensor_from_body_ * (sum_rate_ / sum_time_);
  s.wheel_left_rate = after.left.speed;
  s.wheel_right_rate = after.right.speed;
  s.gyro_bias = bias_;
  Eigen::Vector3d na, ng, nb;
  for (int i = 0; i < 3; ++i) na[i] = normal_(rng_);
  for (int i = 0; i < 3; ++i) ng[i] = normal_(rng_);
  for (int i = 0; i < 3; ++i) nb[i] = normal_(rng_);
  s.measured.specific_force =
      s.truth.specific_force + params_.accel_bias + params_.accel_noise_std * na;
  s.measured.angular_rate = s.truth.angular_rate + bias_ + params_.gyro_noise_std * ng;
  bias_ += params_.gyro_bias_random_walk * std::sqrt(sum_time_) * nb;
  sum_force_.setZero();
  sum_rate_.setZero();
  sum_time_ = 0.0;
  if (!apply_faults(s)) {
    ++withheld_;
    return;
  }

  latest_ = s;
  ++produced_;
  if (count_ == kCapacity) {  // drop the oldest
    head_ = (head_ + 1) % kCapacity;
    --count_;
    ++dropped_;
  }
  ring_[(head_ + count_) % kCapacity] = s;
  ++count_;
}

bool ImuModel::apply_faults(StampedImuSample& s) noexcept {
  const double eps = 1e-9;  // slack on the window edges: sample times carry rounding [s]
  bool deliver = true;
  for (std::size_t i = 0; i < params_.faults.size(); ++i) {
    const ImuFault& f = params_.faults[i];
    switch (f.kind) {
      case ImuFault::Kind::dropout:
        if (s.time >= f.start - eps && s.time < f.end() - eps) deliver = false;
        break;
      case ImuFault::Kind::gyro_bias_step:
        // The jump applies from the first sample at or after start (this one included).
        if (!fault_done_[i] && s.time >= f.start - eps) {
          fault_done_[i] = true;
          bias_ += f.vector;
          s.measured.angular_rate += f.vector;
          s.gyro_bias += f.vector;
        }
        break;
      case ImuFault::Kind::accel_spike:
        if (f.rate_hz > 0.0) {
          if (s.time >= f.start - eps && s.time < f.end() - eps &&
              uniform_(fault_rng_) < f.rate_hz * period_) {
            s.measured.specific_force += f.vector;
            ++spikes_;
          }
        } else if (!fault_done_[i] && s.time >= f.start - eps) {
          fault_done_[i] = true;
          s.measured.specific_force += f.vector;
          ++spikes_;
        }
        break;
    }
  }
  return deliver;
}

StampedImuSample ImuModel::pop() {
  if (count_ == 0) throw std::logic_error("ImuModel::pop: no pending sample");
  StampedImuSample s = ring_[head_];
  head_ = (head_ + 1) % kCapacity;
  --count_;
  return s;
}

}  // namespace sim
}  // namespace lpv_tracker
