// Closed-loop kinematic comparison of the LPV, nonlinear and fixed-gain linear controllers on a
// reference of lines and arcs driven over a +pi/6 ramp and a -pi/6 ramp (the paper's first
// experiment, kinematically). The plant is eq. (5) integrated exactly; the pitch comes from a
// simulated noisy, biased IMU through the Kalman filter of eqs. (23)-(25); a pose disturbance
// is injected at t = 20 s. Prints RMS / max tracking errors per controller and the pitch errors
// of the three estimators. Deterministic (fixed seed).
#include <cmath>
#include <cstdio>
#include <lpv_tracker/lpv_tracker.hpp>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace lpv_tracker;

constexpr double kG = 9.81;         // [m/s^2]
constexpr double kDt = 0.01;        // control and IMU period [s]
constexpr double kDisturbT = 20.0;  // disturbance time [s]

/// Terrain pitch [rad] as a function of the ground distance d [m] the robot has driven:
/// flat, +pi/6 ramp on d in [2, 7], flat, -pi/6 ramp on d in [12, 17], flat; 0.5 m smooth
/// transitions. Returns theta and d theta / d d.
void terrain(double d, double& theta, double& dtheta_dd) {
  const double a = pi<double>() / 6, w = 0.5;
  auto step = [&](double d0, double& ds) {  // smoothstep from 0 to 1 on [d0, d0 + w]
    const double u = std::min(std::max((d - d0) / w, 0.0), 1.0);
    ds = (u > 0 && u < 1) ? 6 * u * (1 - u) / w : 0.0;
    return u * u * (3 - 2 * u);
  };
  double s1, s2, s3, s4;
  const double up = step(2, s1) - step(7, s2), down = step(12, s3) - step(17, s4);
  theta = a * up - a * down;
  dtheta_dd = a * (s1 - s2) - a * (s3 - s4);
}

struct Metrics {
  double sum2[3] = {0, 0, 0};
  double max_e2 = 0;
  double sum2_e1_ramp = 0;  ///< e1^2 while |theta| > 0.5 rad [m^2]
  long n = 0, n_ramp = 0;
  long clamped = 0;
  double rms(int i) const { return std::sqrt(sum2[i] / static_cast<double>(n)); }
};

struct PitchMetrics {
  double sum2[3] = {0, 0, 0};  // kalman, accelerometer, gyro
  long n = 0;
};

ReferenceTrajectory<double> make_reference() {
  ReferenceTrajectoryConfig<double> c;
  c.speed_transition_time = 2.0;  // [s]
  // Base ground speeds chosen so that v_r0 / cos(pi/6) stays inside p in [0.2, 0.5] m/s.
  c.segments = {Segment<double>::line(5.0, 0.30), Segment<double>::arc(1.5, pi<double>() / 2, 0.25),
                Segment<double>::line(5.0, 0.40),
                Segment<double>::arc(1.5, -pi<double>() / 2, 0.30),
                Segment<double>::line(6.0, 0.35)};
  return ReferenceTrajectory<double>(c);
}

Metrics run(const TrackingController<double>& ctrl, const ReferenceTrajectory<double>& ref,
            PitchMetrics* pitch_metrics) {
  std::mt19937 rng(2024u);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double accel_sigma = 0.2, gyro_sigma = 0.005, gyro_bias = 0.01;  // FLU y bias [rad/s]
  KalmanPitchFilter<double> kf;
  AccelerometerPitch<double> acc;
  GyroPitch<double> gyro;
  const ReferenceSample<double> r0 = ref.evaluate(0.0);
  TiltedPose<double> pose{r0.x, r0.y - 0.1, 0.0, r0.psi + 0.1};  // initial offset
  double d = 0.0;
  Command<double> u_prev{}, u_prev2{};  // the last two commands (IMU sees their effect)
  Metrics m;
  const long steps = static_cast<long>(ref.duration() / kDt);
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * kDt;
    double theta, dtheta_dd;
    terrain(d, theta, dtheta_dd);
    const ReferenceSample<double> r = ref.evaluate(t);
    // IMU (FLU): gravity plus forward (dv/dt) and centripetal (v omega) acceleration, white
    // noise, a constant gyro bias.
    const double ground = u_prev.v * std::cos(theta);
    const double a_fwd = (u_prev.v - u_prev2.v) / kDt;
    ImuSample<double> imu;
    imu.specific_force << kG * std::sin(theta) + a_fwd, u_prev.v * u_prev.omega,
        kG * std::cos(theta);
    for (int i = 0; i < 3; ++i) imu.specific_force(i) += accel_sigma * n01(rng);
    imu.angular_rate.y() = -dtheta_dd * ground + gyro_bias + gyro_sigma * n01(rng);
    const double theta_hat = kf.update(imu, kDt).pitch;
    if (pitch_metrics != nullptr) {
      const double e[3] = {theta_hat - theta, acc.update(imu, kDt).pitch - theta,
                           gyro.update(imu, kDt).pitch - theta};
      for (int i = 0; i < 3; ++i) pitch_metrics->sum2[i] += e[i] * e[i];
      ++pitch_metrics->n;
    }
    const ControlResult<double> c = ctrl.compute(planar(pose), r, theta_hat);
    if (c.has(ControlFlag::parameter_clamped)) ++m.clamped;
    for (int i = 0; i < 3; ++i) m.sum2[i] += c.error(i) * c.error(i);
    m.max_e2 = std::max(m.max_e2, std::abs(c.error(1)));
    ++m.n;
    if (std::abs(theta) > 0.5) {
      m.sum2_e1_ramp += c.error(0) * c.error(0);
      ++m.n_ramp;
    }
    // Plant, eq. (5), with the true pitch.
    pose = step_tilted(pose, c.command, theta, kDt);
    d += c.command.v * std::cos(theta) * kDt;
    u_prev2 = u_prev;
    u_prev = c.command;
    if (std::abs(t - kDisturbT) < 0.5 * kDt) {  // pose disturbance
      pose.x += 0.05;
      pose.y -= 0.10;
      pose.psi = wrap_angle(pose.psi + 0.15);
    }
  }
  return m;
}

}  // namespace

int main() {
  const ReferenceTrajectory<double> ref = make_reference();
  TiltCompensationConfig<double> comp;  // feedforward_only: the paper
  TiltCompensationConfig<double> off;
  off.mode = TiltCompensationMode::off;
  const GainSchedule<double> schedule;  // the paper's K(p), eq. (26)
  // Fixed linear gain: the schedule frozen at one operating point, p = 0.3 m/s.
  const double v_nominal = 0.3;
  struct Entry {
    std::string label;
    std::unique_ptr<TrackingController<double>> ctrl;
  };
  std::vector<Entry> entries;
  entries.push_back({"lpv", std::make_unique<LpvController<double>>(schedule, comp)});
  entries.push_back({"nonlinear", std::make_unique<NonlinearController<double>>(
                                      NonlinearControllerConfig<double>{}, comp)});
  entries.push_back(
      {"linear", std::make_unique<LinearController<double>>(schedule.at(v_nominal).K, comp)});
  entries.push_back(
      {"lpv (no tilt comp.)", std::make_unique<LpvController<double>>(schedule, off)});

  std::printf(
      "Kinematic closed loop, eq. (5): %.1f m of lines and arcs, %.1f s, ramps of +-30 deg,\n"
      "Kalman-fused pitch, pose disturbance at t = %.0f s.\n\n",
      ref.length(), ref.duration(), kDisturbT);
  std::printf("%-22s %10s %10s %11s %11s %16s %9s\n", "controller", "rms e1[m]", "rms e2[m]",
              "rms e3[rad]", "max|e2|[m]", "rms e1 ramps[m]", "clamped");
  PitchMetrics pm;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Metrics m = run(*entries[i].ctrl, ref, i == 0 ? &pm : nullptr);
    std::printf("%-22s %10.4f %10.4f %11.4f %11.4f %16.4f %8.1f%%\n", entries[i].label.c_str(),
                m.rms(0), m.rms(1), m.rms(2), m.max_e2,
                std::sqrt(m.sum2_e1_ramp / static_cast<double>(std::max(m.n_ramp, 1L))),
                100.0 * static_cast<double>(m.clamped) / static_cast<double>(m.n));
  }
  std::printf(
      "\nPitch estimation (lpv run): rms error [rad]  kalman %.4f  accelerometer %.4f  "
      "gyro %.4f\n",
      std::sqrt(pm.sum2[0] / pm.n), std::sqrt(pm.sum2[1] / pm.n), std::sqrt(pm.sum2[2] / pm.n));
  return 0;
}
