// One control step of each controller, one Kalman predict+update, one odometry-aided
// inclination update, one reference evaluation, each on a streamed realistic input (a generated
// trajectory with tracking errors, a generated IMU stream), and the floors they are measured
// against: a minimal hand-written LPV step and a minimal hand-written scalar 2-state Kalman
// filter of the same maths. The steps' status goes into the counters (ok_fraction), and a step
// that is not ok fails its benchmark (SkipWithError; the binary then exits 1). After the runs a
// table gives each figure as a ratio to its floor, and a second one the BM_Paired* ratios: the
// step and its floor timed in alternating blocks of the same stream (paired_blocks.hpp), the
// ratio to quote on a shared machine.
//   lpv_tracker_bench [--dt=SECONDS] [benchmark flags]
// --dt overrides the streams' sample period (default 0.01 s): --dt=0 makes every Kalman step
// invalid_dt, which must fail the Kalman benchmarks (tests/bench: the benchmarks cannot lie).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include <lpv_tracker/lpv_tracker.hpp>

#include "paired_blocks.hpp"

namespace {

using namespace lpv_tracker;

double g_dt = 0.01;     // --dt [s]
bool g_failed = false;  // a benchmark was failed with SkipWithError

void fail(benchmark::State& state, const char* why) {
  g_failed = true;
  state.SkipWithError(why);
}

template <typename S>
ReferenceTrajectory<S> bench_reference() {
  ReferenceTrajectoryConfig<S> c;
  c.speed_transition_time = S(2);
  c.segments = {Segment<S>::line(S(4), S(0.3)), Segment<S>::arc(S(2), S(1.2), S(0.4)),
                Segment<S>::line(S(3), S(0.25)), Segment<S>::arc(S(1.5), S(-1.5), S(0.35)),
                Segment<S>::line(S(4), S(0.4))};
  return ReferenceTrajectory<S>(c);
}

constexpr int kStreamSize = 4096;  // samples; a power of two (index & (kStreamSize - 1))

/// The controller's inputs along bench_reference() sampled every 10 ms: the reference, a robot
/// pose off it by a few cm and degrees (varying), and a pitch estimate of a robot climbing and
/// descending 15 deg ramps (|theta| <= 0.26 rad, inside the clamp).
template <typename S>
struct TrackingStream {
  Pose2<S> pose[kStreamSize];
  ReferenceSample<S> ref[kStreamSize];
  S theta[kStreamSize];

  TrackingStream() {
    const ReferenceTrajectory<double> r = bench_reference<double>();
    for (int k = 0; k < kStreamSize; ++k) {
      const double t = std::fmod(k * 0.01, r.duration());
      const ReferenceSample<double> s = r.evaluate(t);
      ref[k].x = S(s.x), ref[k].y = S(s.y), ref[k].psi = S(s.psi), ref[k].v_r0 = S(s.v_r0);
      ref[k].omega_r = S(s.omega_r), ref[k].curvature = S(s.curvature), ref[k].s = S(s.s);
      ref[k].segment = s.segment;
      pose[k].x = S(s.x - 0.03 * std::cos(0.7 * t));
      pose[k].y = S(s.y + 0.02 * std::sin(0.9 * t));
      pose[k].psi = S(wrap_angle(s.psi + 0.05 * std::sin(1.3 * t)));
      theta[k] = S(0.26 * std::sin(0.2 * t));
    }
  }
};

/// An IMU of a robot pitching on ramps (theta = 0.25 sin(0.2 t) rad) with a little own
/// acceleration, accelerometer noise 0.05 m/s^2 and gyro noise 0.002 rad/s (deterministic),
/// a gyro bias of 0.01 rad/s; FLU axes, a_x = g sin(theta), nose-up rate = -angular_rate.y().
template <typename S>
struct PitchStream {
  ImuSample<S> imu[kStreamSize];

  PitchStream() {
    unsigned noise = 2024;
    auto jitter = [&noise]() {  // small deterministic noise in [-0.5, 0.5)
      noise = noise * 1664525u + 1013904223u;
      return double(noise >> 8) / double(1u << 24) - 0.5;
    };
    for (int k = 0; k < kStreamSize; ++k) {
      const double t = k * 0.01, g = 9.81;
      const double th = 0.25 * std::sin(0.2 * t), rate = 0.05 * std::cos(0.2 * t);
      const double own = 0.3 * std::sin(0.8 * t);  // along-track acceleration [m/s^2]
      imu[k].specific_force << S(g * std::sin(th) + own + 0.05 * jitter()), S(0.05 * jitter()),
          S(g * std::cos(th) + 0.05 * jitter());
      imu[k].angular_rate << S(0.002 * jitter()), S(-rate + 0.01 + 0.002 * jitter()),
          S(0.3 * std::sin(0.3 * t));
    }
  }
};

// ---------------------------------------------------------------------------------------
// Floors: the same maths written by hand as plainly as possible (no Eigen, no virtual call,
// no status beyond one finiteness check), on the same streams.

/// eq. (6), (8), (11) with K(p) = K0 + p K1: the paper's LPV step with the clamps of
/// tilt_compensation.hpp and gain_schedule.hpp.
template <typename S>
struct FloorLpv {
  S k0[6], k1[6];
  S p_min, p_max, max_tilt;
  explicit FloorLpv(const GainSchedule<S>& g) : p_min(g.p_min), p_max(g.p_max) {
    for (int i = 0; i < 6; ++i) k0[i] = g.K0(i / 3, i % 3), k1[i] = g.K1(i / 3, i % 3);
    max_tilt = TiltCompensationConfig<S>{}.max_tilt;
  }
  struct Out {
    S v, omega, e1, e2, e3, v_r, p;
    bool ok;
  };
  Out step(const Pose2<S>& pose, const ReferenceSample<S>& ref, S theta) const {
    const S pi = S(3.14159265358979323846);
    const S dx = ref.x - pose.x, dy = ref.y - pose.y;
    const S c = std::cos(pose.psi), s = std::sin(pose.psi);
    Out o;
    o.e1 = c * dx + s * dy;
    o.e2 = -s * dx + c * dy;
    o.e3 = ref.psi - pose.psi;
    if (o.e3 > pi) o.e3 -= S(2) * pi;
    if (o.e3 <= -pi) o.e3 += S(2) * pi;
    const S th = theta > max_tilt ? max_tilt : theta < -max_tilt ? -max_tilt : theta;
    o.v_r = ref.v_r0 / std::cos(th);
    o.p = o.v_r < p_min ? p_min : o.v_r > p_max ? p_max : o.v_r;
    S k[6];
    for (int i = 0; i < 6; ++i) k[i] = k0[i] + o.p * k1[i];
    o.v = o.v_r * std::cos(o.e3) + k[0] * o.e1 + k[1] * o.e2 + k[2] * o.e3;
    o.omega = ref.omega_r + k[3] * o.e1 + k[4] * o.e2 + k[5] * o.e3;
    o.ok = std::isfinite(o.v + o.omega);
    return o;
  }
};

/// The textbook 2-state filter of eqs. (21), (23)-(25): x = (theta, b), F = [[1, -dt], [0, 1]],
/// H = [1, 0], Q = q diag(dt^2 / 2, dt), scalar innovation; P in three scalars, the standard
/// (I - K H) P update. Publishes what KalmanPitchFilter publishes (a PitchEstimate).
struct StdAtan2 {
  template <typename S>
  S operator()(S y, S x) const {
    return std::atan2(y, x);
  }
};
struct FastAtan2 {
  template <typename S>
  S operator()(S y, S x) const {
    return fast_atan2(y, x);
  }
};

template <typename S, typename Atan2 = StdAtan2>
struct FloorKalman {
  S th = S(0), b = S(0), p00 = S(1e-2), p01 = S(0), p11 = S(2.5e-3);
  S q = S(0.01), r = S(4e-4);
  PitchEstimate<S> step(const ImuSample<S>& imu, S dt) {
    PitchEstimate<S> e;
    if (!(dt > S(0))) {
      e.status = EstimatorStatus::invalid_dt;
      return e;
    }
    const S w = -imu.angular_rate.y();
    th += dt * (w - b);
    const S p01n = p01 - dt * p11;
    p00 = p00 - dt * (p01 + p01n) + q * dt * dt / S(2);
    p01 = p01n;
    p11 = p11 + q * dt;
    const S ax = imu.specific_force.x(), ay = imu.specific_force.y(), az = imu.specific_force.z();
    const S y = Atan2{}(ax, std::sqrt(ay * ay + az * az));
    const S sv = p00 + r, nu = y - th;
    const S k0 = p00 / sv, k1 = p01 / sv;
    th += k0 * nu;
    b += k1 * nu;
    p11 -= k1 * p01;
    p01 -= k1 * p00;
    p00 -= k0 * p00;
    e.pitch = th, e.bias = b;
    e.covariance(0, 0) = p00, e.covariance(0, 1) = p01, e.covariance(1, 0) = p01;
    e.covariance(1, 1) = p11;
    e.innovation = nu, e.innovation_variance = sv, e.gain(0) = k0, e.gain(1) = k1;
    e.measurement_used = true;
    e.status = std::isfinite(th + b + p00 + p01 + p11) ? EstimatorStatus::ok
                                                        : EstimatorStatus::invalid_input;
    return e;
  }
};

/// The inclination filter's maths (inclination_filter.hpp, docs/design.md 3.11) written out in
/// scalars: own acceleration from the odometry and the gyro, u and E = [e1, e2] turned by
/// Rodrigues, the 5x5 error covariance's upper triangle predicted and updated with the joint
/// 2x2 tangent update in units of g (the tangent rows' short form r S^-1 P_d:), the NIS with the
/// part along u, u and E renormalised (1/sqrt's series), roll and pitch (fast_atan2, as the
/// filter) and var(theta) published; 1/dt and the process noises computed once per spacing, as
/// the filter. No gate, no status, no finiteness check.
struct FloorInclination {
  double u[3] = {0, 0, 1}, e1[3] = {1, 0, 0}, e2[3] = {0, 1, 0}, b[3] = {0, 0, 0};
  double P[5][5] = {};  // upper triangle
  double w_last[3] = {0, 0, 0}, v_last = 0;
  double g = 9.81, inv_g = 1 / 9.81, r, inv_s_along, qa, qb;
  double lever[3] = {0.10, 0.0, 0.035}, axle = 0.075;
  double last_dt = 0, inv_dt = 0, qa_dt = 0, qb_dt = 0;
  double nis = 0;
  FloorInclination() {
    const InclinationFilterConfig<double> c;
    r = (c.accel_noise_std * c.accel_noise_std + c.aided_residual_std * c.aided_residual_std) *
        inv_g * inv_g;  // in units of g
    inv_s_along = 1.0 / (1e-4 + r);
    qa = c.rate_noise_density * c.rate_noise_density;
    qb = c.bias_random_walk * c.bias_random_walk;
    P[0][0] = P[1][1] = r;
    P[2][2] = P[3][3] = P[4][4] = c.p0_bias;
  }
  static double dot(const double* a, const double* c) {
    return a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
  }
  PitchEstimate<double> step(const ImuSample<double>& imu, const OdometrySample<double>& odo,
                             double dt) {
    if (dt != last_dt) last_dt = dt, inv_dt = 1.0 / dt, qa_dt = qa * dt, qb_dt = qb * dt;
    double w[3];
    for (int i = 0; i < 3; ++i) w[i] = imu.angular_rate(i) - b[i];
    // own acceleration: (dv/dt, w_z v, -w_y v) + alpha x r + w x (w x r)
    const double v = odo.speed + axle * w[1];
    const double vm = 0.5 * (v + v_last), vd = (v - v_last) * inv_dt;
    v_last = v;
    double al[3];
    for (int i = 0; i < 3; ++i) al[i] = (w[i] - w_last[i]) * inv_dt, w_last[i] = w[i];
    const double* l = lever;
    const double wl[3] = {w[1] * l[2] - w[2] * l[1], w[2] * l[0] - w[0] * l[2],
                          w[0] * l[1] - w[1] * l[0]};
    double y[3] = {vd, w[2] * vm, -w[1] * vm};
    y[0] += al[1] * l[2] - al[2] * l[1] + w[1] * wl[2] - w[2] * wl[1];
    y[1] += al[2] * l[0] - al[0] * l[2] + w[2] * wl[0] - w[0] * wl[2];
    y[2] += al[0] * l[1] - al[1] * l[0] + w[0] * wl[1] - w[1] * wl[0];
    for (int i = 0; i < 3; ++i) y[i] = imu.specific_force(i) - y[i];
    // predict: Rot = I + c1 [a]x + c2 (a a^T - t2 I), a = -w dt
    const double a[3] = {-dt * w[0], -dt * w[1], -dt * w[2]};
    const double t2 = dot(a, a);
    const double c1 = 1 - t2 * (1.0 / 6) * (1 - t2 * (1.0 / 20));
    const double c2 = 0.5 - t2 * (1.0 / 24) * (1 - t2 * (1.0 / 30));
    const double d = 1 - c2 * t2;
    const double xy = c2 * a[0] * a[1], xz = c2 * a[0] * a[2], yz = c2 * a[1] * a[2];
    const double R[3][3] = {{d + c2 * a[0] * a[0], xy - c1 * a[2], xz + c1 * a[1]},
                            {xy + c1 * a[2], d + c2 * a[1] * a[1], yz - c1 * a[0]},
                            {xz - c1 * a[1], yz + c1 * a[0], d + c2 * a[2] * a[2]}};
    double un[3], e1n[3], e2n[3];
    for (int i = 0; i < 3; ++i) {
      un[i] = dot(R[i], u), e1n[i] = dot(R[i], e1), e2n[i] = dot(R[i], e2);
    }
    // P_db += G P_bb (rows q = p + h), P_dd += g (p + q)^T (off-diagonal p0 g1 + g0 q1)
    double g0[3], g1[3], q0[3], q1[3], s0[3], s1[3];
    for (int i = 0; i < 3; ++i) g0[i] = dt * e2n[i], g1[i] = -dt * e1n[i];
    const double pb[3][3] = {{P[2][2], P[2][3], P[2][4]}, {P[2][3], P[3][3], P[3][4]},
                             {P[2][4], P[3][4], P[4][4]}};
    const double p0[3] = {P[0][2], P[0][3], P[0][4]}, p1[3] = {P[1][2], P[1][3], P[1][4]};
    for (int i = 0; i < 3; ++i) {
      q0[i] = p0[i] + dot(pb[i], g0), q1[i] = p1[i] + dot(pb[i], g1);
      s0[i] = p0[i] + q0[i], s1[i] = p1[i] + q1[i];
    }
    P[0][0] += dot(g0, s0) + qa_dt;
    P[0][1] += dot(g1, p0) + dot(g0, q1);
    P[1][1] += dot(g1, s1) + qa_dt;
    for (int j = 0; j < 3; ++j) P[0][2 + j] = q0[j], P[1][2 + j] = q1[j];
    for (int j = 2; j < 5; ++j) P[j][j] += qb_dt;
    // update in units of g: nu = y - g u split in (e1, e2, u); S = P_dd + r I2
    const double nu[3] = {y[0] - g * un[0], y[1] - g * un[1], y[2] - g * un[2]};
    const double n0 = inv_g * dot(e1n, nu), n1 = inv_g * dot(e2n, nu), na = inv_g * dot(un, nu);
    const double s00 = P[0][0] + r, s11 = P[1][1] + r;
    const double id = 1.0 / (s00 * s11 - P[0][1] * P[0][1]);
    const double i00 = id * s11, i01 = -id * P[0][1], i11 = id * s00;
    const double w0 = i00 * n0 + i01 * n1, w1 = i01 * n0 + i11 * n1;
    nis = n0 * w0 + n1 * w1 + na * na * inv_s_along;
    // K = L S^-1 (rows m), L = P_:d; tangent rows r m, bias block -= K_b L_b^T
    double l0[5], l1[5], m0[5], m1[5];
    for (int i = 0; i < 5; ++i) l0[i] = P[0][i], l1[i] = i == 0 ? P[0][1] : P[1][i];  // P_:0, P_:1
    for (int i = 0; i < 5; ++i) {
      m0[i] = i00 * l0[i] + i01 * l1[i];
      m1[i] = i01 * l0[i] + i11 * l1[i];
    }
    for (int j = 0; j < 5; ++j) P[0][j] = r * m0[j];
    for (int j = 1; j < 5; ++j) P[1][j] = r * m1[j];
    for (int j = 2; j < 5; ++j)
      for (int i = 2; i <= j; ++i) P[i][j] -= m0[i] * l0[j] + m1[i] * l1[j];
    const double d1 = n0 - r * w0, d2 = n1 - r * w1;  // L_d S^-1 nu_d
    for (int i = 0; i < 3; ++i) {
      un[i] += d1 * e1n[i] + d2 * e2n[i];
      b[i] += m0[2 + i] * n0 + m1[2 + i] * n1;
    }
    // renormalise u, e1 across u, e2 = u x e1
    const double du = dot(un, un) - 1, ku = 1 + du * (-0.5 + du * (0.375 - du * 0.3125));
    for (int i = 0; i < 3; ++i) u[i] = un[i] * ku;
    const double eu = dot(e1n, u);
    for (int i = 0; i < 3; ++i) e1n[i] -= eu * u[i];
    const double de = dot(e1n, e1n) - 1, ke = 1 + de * (-0.5 + de * (0.375 - de * 0.3125));
    for (int i = 0; i < 3; ++i) e1[i] = e1n[i] * ke;
    e2[0] = u[1] * e1[2] - u[2] * e1[1], e2[1] = u[2] * e1[0] - u[0] * e1[2];
    e2[2] = u[0] * e1[1] - u[1] * e1[0];
    // publish: roll, pitch, var(theta) = c^T P_dd c, c = E^T d theta/du = (e1_x, e2_x) / rho
    PitchEstimate<double> e;
    const double rho = std::sqrt(u[1] * u[1] + u[2] * u[2]), inv = 1.0 / rho;
    e.roll = fast_atan2(u[1], u[2]);  // as the filter (fast_atan2.hpp)
    e.pitch = fast_atan2(u[0], rho);
    const double k0 = e1[0] * inv, k1 = e2[0] * inv;
    const double pt = k0 * k0 * P[0][0] + 2 * k0 * k1 * P[0][1] + k1 * k1 * P[1][1];
    const double ptb = -(k0 * P[0][3] + k1 * P[1][3]);
    e.covariance << pt, ptb, ptb, P[3][3];
    e.bias = -b[1];
    e.measurement_used = true;
    e.status = EstimatorStatus::ok;
    return e;
  }
  void init(const ImuSample<double>& imu, const OdometrySample<double>& odo) {
    const Vector3<double> f = imu.specific_force.normalized();
    for (int i = 0; i < 3; ++i) u[i] = f(i), w_last[i] = imu.angular_rate(i) - b[i];
    const Vector3<double> x = (Vector3<double>::UnitX() - f * f.x()).normalized(), z = f.cross(x);
    for (int i = 0; i < 3; ++i) e1[i] = x(i), e2[i] = z(i);
    v_last = odo.speed + axle * w_last[1];
  }
};

// ---------------------------------------------------------------------------------------

template <typename Controller, typename S>
void run_controller(benchmark::State& state, const Controller& ctrl) {
  static const TrackingStream<S> in;
  std::int64_t n = 0, ok = 0;
  for (auto _ : state) {
    const int k = int(n & (kStreamSize - 1));
    const ControlResult<S> r = ctrl.compute(in.pose[k], in.ref[k], in.theta[k]);
    benchmark::DoNotOptimize(r);
    ++n;
    ok += r.valid() ? 1 : 0;
  }
  if (ok != n) fail(state, "control step not valid");
  state.counters["ok_fraction"] = n ? double(ok) / double(n) : 0.0;
}

template <typename S>
void BM_LpvStep(benchmark::State& state) {
  const LpvController<S> c;
  run_controller<LpvController<S>, S>(state, c);
}
template <typename S>
void BM_NonlinearStep(benchmark::State& state) {
  const NonlinearController<S> c;
  run_controller<NonlinearController<S>, S>(state, c);
}
template <typename S>
void BM_LinearStep(benchmark::State& state) {
  const LinearController<S> c(GainSchedule<S>{}.at(S(0.35)).K);
  run_controller<LinearController<S>, S>(state, c);
}
// Through the virtual interface (how the apps call it).
void BM_LpvStepVirtual(benchmark::State& state) {
  const LpvController<double> lpv;
  const TrackingController<double>& c = lpv;
  run_controller<TrackingController<double>, double>(state, c);
}

/// The floor of BM_LpvStep.
template <typename S>
void BM_FloorLpvStep(benchmark::State& state) {
  static const TrackingStream<S> in;
  const FloorLpv<S> c{GainSchedule<S>{}};
  std::int64_t n = 0, ok = 0;
  for (auto _ : state) {
    const int k = int(n & (kStreamSize - 1));
    const typename FloorLpv<S>::Out r = c.step(in.pose[k], in.ref[k], in.theta[k]);
    benchmark::DoNotOptimize(r);
    ++n;
    ok += r.ok ? 1 : 0;
  }
  if (ok != n) fail(state, "floor control step not ok");
  state.counters["ok_fraction"] = n ? double(ok) / double(n) : 0.0;
}

/// One Kalman predict + update (eqs. 21, 23-25) per streamed IMU sample; every step after the
/// first must be ok (--dt=0 makes them invalid_dt: the benchmark fails).
/// The filter under test (std::atan2 or fast_atan2), initialised on the stream's first sample.
template <typename S, bool kFastAtan2>
KalmanPitchFilter<S> initialised_kalman(const PitchStream<S>& in) {
  KalmanPitchConfig<S> cfg;
  cfg.fast_atan2 = kFastAtan2;
  KalmanPitchFilter<S> kf(cfg);
  kf.update(in.imu[0], S(g_dt));
  return kf;
}

template <typename S, bool kFastAtan2 = false>
void run_kalman(benchmark::State& state) {
  static const PitchStream<S> in;
  KalmanPitchFilter<S> kf = initialised_kalman<S, kFastAtan2>(in);
  const S dt = S(g_dt);
  std::int64_t n = 0, ok = 0;
  for (auto _ : state) {
    const int k = int(++n & (kStreamSize - 1));
    const PitchEstimate<S> e = kf.update(in.imu[k], dt);
    benchmark::DoNotOptimize(e);
    ok += e.status == EstimatorStatus::ok ? 1 : 0;
  }
  if (ok != n) fail(state, "Kalman step not ok");
  state.counters["ok_fraction"] = n ? double(ok) / double(n) : 0.0;
}
template <typename S>
void BM_KalmanStep(benchmark::State& state) {
  run_kalman<S, false>(state);
}
/// With KalmanPitchConfig::fast_atan2 (fast_atan2.hpp); its floor uses the same fast_atan2.
template <typename S>
void BM_KalmanStepFastAtan2(benchmark::State& state) {
  run_kalman<S, true>(state);
}

/// The floor of BM_KalmanStep (std::atan2) or of BM_KalmanStepFastAtan2 (fast_atan2).
template <typename S, typename Atan2 = StdAtan2>
void run_floor_kalman(benchmark::State& state) {
  static const PitchStream<S> in;
  FloorKalman<S, Atan2> kf;
  const S dt = S(g_dt);
  std::int64_t n = 0, ok = 0;
  for (auto _ : state) {
    const int k = int(++n & (kStreamSize - 1));
    const PitchEstimate<S> e = kf.step(in.imu[k], dt);
    benchmark::DoNotOptimize(e);
    ok += e.status == EstimatorStatus::ok ? 1 : 0;
  }
  if (ok != n) fail(state, "floor Kalman step not ok");
  state.counters["ok_fraction"] = n ? double(ok) / double(n) : 0.0;
}
template <typename S>
void BM_FloorKalmanStep(benchmark::State& state) {
  run_floor_kalman<S, StdAtan2>(state);
}
template <typename S>
void BM_FloorKalmanStepFastAtan2(benchmark::State& state) {
  run_floor_kalman<S, FastAtan2>(state);
}

// predict() + correct() directly (no input checks, no atan2 of eq. (21)), on the stream's
// accelerometer pitch.
void BM_KalmanPredictCorrect(benchmark::State& state) {
  static const PitchStream<double> in;
  static std::vector<double> theta_a = [] {
    std::vector<double> v(kStreamSize);
    for (int k = 0; k < kStreamSize; ++k) v[k] = accelerometer_pitch(in.imu[k].specific_force);
    return v;
  }();
  KalmanPitchFilter<double> kf;
  std::int64_t n = 0;
  for (auto _ : state) {
    const int k = int(++n & (kStreamSize - 1));
    kf.predict(-in.imu[k].angular_rate.y(), g_dt);
    benchmark::DoNotOptimize(kf.correct(theta_a[k]));
  }
}

/// A stream of IMU samples and wheel odometry of a robot driving S-curves on a 15 deg slope
/// (speed 0.2..0.5 m/s, turning +-0.6 rad/s; exact kinematics plus a little noise), 100 Hz.
struct InclinationStream {
  static constexpr int kSize = 4096;
  ImuSample<double> imu[kSize];
  OdometrySample<double> odo[kSize];

  InclinationStream() {
    const double dt = 0.01, slope = 0.26, g = 9.81, radius = 0.075;
    const Vector3<double> lever(0.10, 0.0, 0.035);
    double psi = 0, v_prev = 0.35;  // v(0): the stream starts in steady motion
    Vector3<double> w_prev = Vector3<double>::Zero();
    unsigned noise = 12345;
    auto jitter = [&noise]() {  // small deterministic noise in [-0.5, 0.5)
      noise = noise * 1664525u + 1013904223u;
      return double(noise >> 8) / double(1u << 24) - 0.5;
    };
    for (int k = 0; k < kSize; ++k) {
      const double t = k * dt;
      const double v = 0.35 + 0.15 * std::sin(0.5 * t);
      const Vector3<double> w(0, 0, 0.6 * std::sin(0.3 * t));
      psi += w.z() * dt;
      const Eigen::Matrix3d R = Eigen::AngleAxisd(slope, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Vector3<double> a =
          own_acceleration((v + v_prev) / 2, (v - v_prev) / dt, w,
                           Vector3<double>((w - w_prev) / dt), lever);
      imu[k].specific_force = a + R.transpose() * Vector3<double>(0, 0, g);
      imu[k].angular_rate = w;
      for (int i = 0; i < 3; ++i) {
        imu[k].specific_force(i) += 0.05 * jitter();
        imu[k].angular_rate(i) += 0.002 * jitter();
      }
      const double half = w.z() * 0.17 / radius;
      odo[k] = odometry_from_wheel_rates(v / radius - half, v / radius + half, radius);
      v_prev = v;
      w_prev = w;
    }
  }
};

// One odometry-aided inclination update (predict, own-acceleration removal, gated 3-axis
// gravity update) on a streamed realistic input; the status must be ok.
void BM_InclinationAidedUpdate(benchmark::State& state) {
  static const InclinationStream stream;
  InclinationFilter<double> f;
  f.update_with_odometry(stream.imu[0], stream.odo[0], 0.0);  // initialise
  int k = 1;
  for (auto _ : state) {
    const PitchEstimate<double>& e = f.update_with_odometry(stream.imu[k], stream.odo[k], 0.01);
    benchmark::DoNotOptimize(e);
    if (e.status != EstimatorStatus::ok) {  // fails the benchmark and the binary (exit 1)
      fail(state, "inclination update not ok");
      break;
    }
    if (++k == InclinationStream::kSize) {  // the stream is not periodic: start again, untimed
      state.PauseTiming();
      f.reset();
      f.update_with_odometry(stream.imu[0], stream.odo[0], 0.0);
      k = 1;
      state.ResumeTiming();
    }
  }
}

/// The floor of BM_InclinationAidedUpdate, on the same stream.
void BM_FloorInclinationAidedUpdate(benchmark::State& state) {
  static const InclinationStream stream;
  FloorInclination f;
  f.init(stream.imu[0], stream.odo[0]);
  int k = 1;
  for (auto _ : state) {
    const PitchEstimate<double> e = f.step(stream.imu[k], stream.odo[k], 0.01);
    benchmark::DoNotOptimize(e);
    if (++k == InclinationStream::kSize) {  // as BM_InclinationAidedUpdate: start again, untimed
      state.PauseTiming();
      f = FloorInclination{};
      f.init(stream.imu[0], stream.odo[0]);
      k = 1;
      state.ResumeTiming();
    }
  }
}

// ---------------------------------------------------------------------------------------
// Each step and its floor side by side (paired_blocks.hpp): the `ratio` counter is the one to
// quote; the separate benchmarks above give the absolute times.

constexpr int kPairBlock = 128;  // steps per timed block (a pair of blocks: ~15-40 us)

/// BM_KalmanStep (or its fast_atan2 variant) and its floor on the same stream.
template <typename S, bool kFastAtan2 = false>
void BM_PairedKalmanStep(benchmark::State& state) {
  static const PitchStream<S> in;
  KalmanPitchFilter<S> kf = initialised_kalman<S, kFastAtan2>(in);
  FloorKalman<S, std::conditional_t<kFastAtan2, FastAtan2, StdAtan2>> floor_kf;
  const S dt = S(g_dt);
  int i = 0, j = 0;
  auto ours = [&] {
    const PitchEstimate<S> e = kf.update(in.imu[++i & (kStreamSize - 1)], dt);
    benchmark::DoNotOptimize(e);
    return e.status == EstimatorStatus::ok;
  };
  auto floor = [&] {
    const PitchEstimate<S> e = floor_kf.step(in.imu[++j & (kStreamSize - 1)], dt);
    benchmark::DoNotOptimize(e);
    return e.status == EstimatorStatus::ok;
  };
  if (lpv_tracker_bench::run_paired_blocks<kPairBlock>(state, ours, floor) != 0)
    fail(state, "Kalman step not ok");
}

/// BM_LpvStep and BM_FloorLpvStep on the same stream.
template <typename S>
void BM_PairedLpvStep(benchmark::State& state) {
  static const TrackingStream<S> in;
  const LpvController<S> lpv;
  const FloorLpv<S> floor_lpv{GainSchedule<S>{}};
  int i = 0, j = 0;
  auto ours = [&] {
    const int k = ++i & (kStreamSize - 1);
    const ControlResult<S> r = lpv.compute(in.pose[k], in.ref[k], in.theta[k]);
    benchmark::DoNotOptimize(r);
    return r.valid();
  };
  auto floor = [&] {
    const int k = ++j & (kStreamSize - 1);
    const typename FloorLpv<S>::Out r = floor_lpv.step(in.pose[k], in.ref[k], in.theta[k]);
    benchmark::DoNotOptimize(r);
    return r.ok;
  };
  if (lpv_tracker_bench::run_paired_blocks<kPairBlock>(state, ours, floor) != 0)
    fail(state, "control step not valid");
}

/// BM_InclinationAidedUpdate and its floor on the same stream; each starts the (not periodic)
/// stream again after its last sample, inside its block (one restart per 4095 steps).
void BM_PairedInclinationAidedUpdate(benchmark::State& state) {
  static const InclinationStream stream;
  InclinationFilter<double> f;
  FloorInclination floor_f;
  int i = InclinationStream::kSize, j = InclinationStream::kSize;
  auto ours = [&] {
    if (i == InclinationStream::kSize) {
      f.reset();
      f.update_with_odometry(stream.imu[0], stream.odo[0], 0.0);
      i = 1;
    }
    const PitchEstimate<double>& e = f.update_with_odometry(stream.imu[i], stream.odo[i], 0.01);
    benchmark::DoNotOptimize(e);
    ++i;
    return e.status == EstimatorStatus::ok;
  };
  auto floor = [&] {
    if (j == InclinationStream::kSize) {
      floor_f = FloorInclination{};
      floor_f.init(stream.imu[0], stream.odo[0]);
      j = 1;
    }
    const PitchEstimate<double> e = floor_f.step(stream.imu[j], stream.odo[j], 0.01);
    benchmark::DoNotOptimize(e);
    ++j;
    return true;  // the floor has no status
  };
  if (lpv_tracker_bench::run_paired_blocks<kPairBlock>(state, ours, floor) != 0)
    fail(state, "inclination update not ok");
}

template <typename S>
void BM_ReferenceEvaluate(benchmark::State& state) {
  const ReferenceTrajectory<S> ref = bench_reference<S>();
  const S dt = S(0.0137);
  S t = S(0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(t);
    const ReferenceSample<S> r = ref.evaluate(t);
    benchmark::DoNotOptimize(r);
    t += dt;
    if (t > ref.duration()) t = S(0);
  }
}

void BM_WheelSpeeds(benchmark::State& state) {
  const DiffDriveConfig<double> cfg{0.1, 0.4, 8.0};
  Command<double> c{0.4, 0.7};
  for (auto _ : state) {
    benchmark::DoNotOptimize(c);
    benchmark::DoNotOptimize(to_wheel_speeds(c, cfg));
  }
}

BENCHMARK_TEMPLATE(BM_LpvStep, double);
BENCHMARK_TEMPLATE(BM_LpvStep, float);
BENCHMARK_TEMPLATE(BM_FloorLpvStep, double);
BENCHMARK_TEMPLATE(BM_FloorLpvStep, float);
BENCHMARK(BM_LpvStepVirtual);
BENCHMARK_TEMPLATE(BM_NonlinearStep, double);
BENCHMARK_TEMPLATE(BM_LinearStep, double);
BENCHMARK_TEMPLATE(BM_KalmanStep, double);
BENCHMARK_TEMPLATE(BM_KalmanStep, float);
BENCHMARK_TEMPLATE(BM_FloorKalmanStep, double);
BENCHMARK_TEMPLATE(BM_FloorKalmanStep, float);
BENCHMARK_TEMPLATE(BM_KalmanStepFastAtan2, double);
BENCHMARK_TEMPLATE(BM_KalmanStepFastAtan2, float);
BENCHMARK_TEMPLATE(BM_FloorKalmanStepFastAtan2, double);
BENCHMARK_TEMPLATE(BM_FloorKalmanStepFastAtan2, float);
BENCHMARK(BM_KalmanPredictCorrect);
BENCHMARK(BM_InclinationAidedUpdate);
BENCHMARK(BM_FloorInclinationAidedUpdate);
BENCHMARK_TEMPLATE(BM_PairedKalmanStep, double);
BENCHMARK_TEMPLATE(BM_PairedKalmanStep, float);
BENCHMARK_TEMPLATE(BM_PairedKalmanStep, double, true);
BENCHMARK_TEMPLATE(BM_PairedKalmanStep, float, true);
BENCHMARK_TEMPLATE(BM_PairedLpvStep, double);
BENCHMARK_TEMPLATE(BM_PairedLpvStep, float);
BENCHMARK(BM_PairedInclinationAidedUpdate);
BENCHMARK_TEMPLATE(BM_ReferenceEvaluate, double);
BENCHMARK(BM_WheelSpeeds);

/// The benchmark's floor, by name ("" = none).
std::string floor_of(const std::string& name) {
  static const std::map<std::string, std::string> floors = {
      {"BM_LpvStep<double>", "BM_FloorLpvStep<double>"},
      {"BM_LpvStep<float>", "BM_FloorLpvStep<float>"},
      {"BM_LpvStepVirtual", "BM_FloorLpvStep<double>"},
      {"BM_KalmanStep<double>", "BM_FloorKalmanStep<double>"},
      {"BM_KalmanStep<float>", "BM_FloorKalmanStep<float>"},
      {"BM_KalmanStepFastAtan2<double>", "BM_FloorKalmanStepFastAtan2<double>"},
      {"BM_KalmanStepFastAtan2<float>", "BM_FloorKalmanStepFastAtan2<float>"},
      {"BM_InclinationAidedUpdate", "BM_FloorInclinationAidedUpdate"},
  };
  const auto it = floors.find(name);
  return it == floors.end() ? "" : it->second;
}

/// The console output, then a table of each figure with its floor ratio, on CPU time (on a
/// loaded machine the wall time also counts the waits for a core). With repetitions the medians
/// are compared (--benchmark_report_aggregates_only=true shows only those).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  RatioReporter() : ConsoleReporter(::isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Aggregate && !median) continue;
      if (!median && seen_median_.count(r.run_name.function_name)) continue;
      const std::string name = r.run_name.function_name;
      if (median) seen_median_[name] = true;
      times_[name] = r.GetAdjustedCPUTime();  // the last (median if any) wins
      const auto ratio = r.counters.find("ratio");
      if (ratio != r.counters.end())
        paired_[name] = {r.counters.at("ours_ns").value, r.counters.at("floor_ns").value,
                         ratio->second.value};
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%-30s %10s %10s %7s   %s\n", "benchmark (CPU time)", "time [ns]", "floor [ns]",
                "ratio", "floor");
    for (const auto& [name, t] : times_) {
      const std::string f = floor_of(name);
      const auto it = f.empty() ? times_.end() : times_.find(f);
      if (it == times_.end()) continue;
      std::printf("%-30s %10.2f %10.2f %7.3f   %s\n", name.c_str(), t, it->second,
                  t / it->second, f.c_str());
    }
    if (paired_.empty()) return;
    std::printf("\n%-36s %10s %10s %7s\n", "side by side (blocks of the same stream)",
                "ours [ns]", "floor [ns]", "ratio");
    for (const auto& [name, v] : paired_)
      std::printf("%-36s %10.2f %10.2f %7.3f\n", name.c_str(), v[0], v[1], v[2]);
  }

 private:
  std::map<std::string, std::array<double, 3>> paired_;  ///< ours_ns, floor_ns, ratio
  std::map<std::string, double> times_;
  std::map<std::string, bool> seen_median_;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--dt=", 5) == 0) {
      char* end = nullptr;
      g_dt = std::strtod(argv[i] + 5, &end);
      if (end == argv[i] + 5 || *end != '\0') {
        std::fprintf(stderr, "lpv_tracker_bench: --dt: not a number: %s\n", argv[i] + 5);
        return 2;
      }
      continue;
    }
    args.push_back(argv[i]);
  }
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return g_failed ? 1 : 0;
}
