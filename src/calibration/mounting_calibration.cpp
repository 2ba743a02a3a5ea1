// IMU mounting calibration with Ceres (mounting_calibration.hpp).
#include "lpv_tracker/calibration/mounting_calibration.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>

#include "lpv_tracker/calibration/consistency.hpp"
#include "lpv_tracker/imu_mounting.hpp"

namespace lpv_tracker {
namespace calibration {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string deg(double rad) { return fmt(rad * 180.0 / kPi) + " deg"; }

std::string window_name(std::size_t i) { return "window " + std::to_string(i + 1); }

/// u(phi, theta): gravity's reaction in the body for a tilt of roll phi, pitch theta.
template <typename T>
Eigen::Matrix<T, 3, 1> tilt_direction(const T& roll, const T& pitch) {
  using std::cos;
  using std::sin;
  return {sin(pitch), sin(roll) * cos(pitch), cos(roll) * cos(pitch)};
}

/// (mean_f - g R_bs^T u(sign * tilt)) / se of one window; the tilt from a block of 0, 1 (fall
/// line: pitch) or 2 (roll, pitch) unknowns, else the known one.
template <int kTilt>
struct AccelResidual {
  Eigen::Vector3d mean, se;
  double sign;               ///< -1: the window is its root turned by 180 deg
  double roll0, pitch0;      ///< the known tilt (kTilt == 0)

  template <typename T>
  bool operator()(const T* offsets, const T* gravity, T* residual) const {
    return eval(offsets, gravity, T(roll0), T(pitch0), residual);
  }
  template <typename T>
  bool operator()(const T* offsets, const T* gravity, const T* tilt, T* residual) const {
    if (kTilt == 1) return eval(offsets, gravity, T(0), tilt[0], residual);
    return eval(offsets, gravity, tilt[0], tilt[1], residual);
  }

 private:
  template <typename T>
  bool eval(const T* o, const T* g, const T& roll, const T& pitch, T* r) const {
    const Matrix3<T> R = imu_mounting_rotation(o[0], o[1], o[2]);
    const Eigen::Matrix<T, 3, 1> f =
        g[0] * (R.transpose() * tilt_direction(T(sign) * roll, T(sign) * pitch));
    for (int k = 0; k < 3; ++k) r[k] = (T(mean(k)) - f(k)) / T(se(k));
    return true;
  }
};

struct Prepared {
  std::vector<WindowFit> fits;
  std::vector<std::vector<Eigen::Vector3d>> force_blocks, rate_blocks;
};

Prepared prepare(const ImuRecording& rec, const std::vector<RestWindow>& windows,
                 const MountingOptions& o) {
  if (windows.empty())
    throw std::invalid_argument(rec.file + ": no rest windows (--window): nothing to fit");
  const double t_first = rec.time.front(), t_last = rec.time.back();
  const std::size_t block = std::max<std::size_t>(1, std::size_t(std::lround(o.block_seconds /
                                                                             rec.period)));
  Prepared p;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const RestWindow& w = windows[i];
    const std::string at = rec.file + ": " + window_name(i) + " [" + fmt(w.start) + ", " +
                           fmt(w.end) + "] s: ";
    if (!std::isfinite(w.start) || !std::isfinite(w.end) || !(w.start < w.end))
      throw std::invalid_argument(at + "needs finite start < end");
    if (w.start < t_first - 1e-9 || w.end > t_last + 1e-9)
      throw std::invalid_argument(at + "outside the recording [" + fmt(t_first) + ", " +
                                  fmt(t_last) + "] s");
    if (w.end - w.start < o.min_window_seconds)
      throw std::invalid_argument(at + "shorter than " + fmt(o.min_window_seconds) +
                                  " s (MountingOptions.min_window_seconds)");
    if ((w.ground == RestGround::reverse || w.ground == RestGround::same) &&
        !(w.other >= 0 && std::size_t(w.other) < i))
      throw std::invalid_argument(at + to_string(w.ground) +
                                  " needs an earlier window's number (1.." + std::to_string(i) +
                                  ")");
    if (w.ground == RestGround::known &&
        !(std::isfinite(w.roll) && std::isfinite(w.pitch) && std::fabs(w.roll) < kPi / 2 &&
          std::fabs(w.pitch) < kPi / 2))
      throw std::invalid_argument(at + "a known tilt must be finite, within +-90 deg");
    for (std::size_t j = 0; j < i; ++j)
      if (w.start < windows[j].end && windows[j].start < w.end)
        throw std::invalid_argument(at + "overlaps " + window_name(j));
    WindowFit fit;
    fit.start = w.start;
    fit.end = w.end;
    std::vector<Eigen::Vector3d> fb, rb;
    Eigen::Vector3d sf = Eigen::Vector3d::Zero(), sr = Eigen::Vector3d::Zero();
    std::size_t in_block = 0;
    for (std::size_t k = 0; k < rec.samples.size(); ++k) {
      if (rec.time[k] < w.start - 1e-9 || rec.time[k] > w.end + 1e-9) continue;
      sf += rec.samples[k].specific_force;
      sr += rec.samples[k].angular_rate;
      ++fit.samples;
      if (++in_block == block) {  // complete blocks only
        fb.push_back(sf / double(block));
        rb.push_back(sr / double(block));
        sf.setZero(), sr.setZero(), in_block = 0;
      }
    }
    if (fb.size() < 2)
      throw std::invalid_argument(at + "fewer than 2 blocks of " + fmt(o.block_seconds) + " s");
    fit.blocks = fb.size();
    for (std::size_t b = 0; b < fb.size(); ++b) {
      fit.mean_force += fb[b] / double(fb.size());
      fit.mean_rate += rb[b] / double(rb.size());
    }
    p.fits.push_back(fit);
    p.force_blocks.push_back(std::move(fb));
    p.rate_blocks.push_back(std::move(rb));
  }
  return p;
}

/// Pooled per-axis standard deviation of the block means about their window's mean.
Eigen::Vector3d pooled_block_std(const std::vector<std::vector<Eigen::Vector3d>>& blocks,
                                 const std::vector<Eigen::Vector3d>& means) {
  Eigen::Vector3d ss = Eigen::Vector3d::Zero();
  double dof = 0.0;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    for (const Eigen::Vector3d& b : blocks[i]) ss += (b - means[i]).cwiseAbs2();
    dof += double(blocks[i].size()) - 1.0;
  }
  // A noise-free recording: a floor keeps the residuals finite (1e-9 of a unit).
  return (ss / dof).cwiseSqrt().cwiseMax(1e-9);
}

/// The root of window i (following reverse / same) and the sign of its tilt relative to it.
std::pair<std::size_t, double> root_of(const std::vector<RestWindow>& w, std::size_t i) {
  double sign = 1.0;
  while (w[i].ground == RestGround::reverse || w[i].ground == RestGround::same) {
    if (w[i].ground == RestGround::reverse) sign = -sign;
    i = std::size_t(w[i].other);
  }
  return {i, sign};
}

/// Gyro bias by generalised least squares per axis: w_i = b + e_i,
/// Cov(e) = diag(se_i^2) + rw^2 K, K_ij = min(|d_i|, |d_j|) when t_i, t_j lie on the same side
/// of the recording's middle t_c (d = t - t_c; a random walk from t_c both ways), else 0.
void fit_gyro_bias(const Prepared& p, const ImuRecording& rec, const MountingOptions& o,
                   MountingResult& res) {
  const std::size_t n = p.fits.size();
  const double tc = 0.5 * (rec.time.front() + rec.time.back());
  Eigen::VectorXd d(n);
  for (std::size_t i = 0; i < n; ++i) d(i) = 0.5 * (p.fits[i].start + p.fits[i].end) - tc;
  res.gyro_chi_square = 0.0;
  for (int a = 0; a < 3; ++a) {
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd m(n);
    for (std::size_t i = 0; i < n; ++i) {
      m(i) = p.fits[i].mean_rate(a);
      const double se = res.gyro_block_std(a) / std::sqrt(double(p.fits[i].blocks));
      C(i, i) = se * se;
      for (std::size_t j = 0; j < n; ++j)
        if (d(i) * d(j) > 0.0)
          C(i, j) += o.gyro_bias_random_walk * o.gyro_bias_random_walk *
                     std::min(std::fabs(d(i)), std::fabs(d(j)));
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(C);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
    const Eigen::VectorXd ci1 = llt.solve(ones);
    const double info = ones.dot(ci1);
    res.gyro_bias(a) = ci1.dot(m) / info;
    res.se_gyro_bias(a) = std::sqrt(1.0 / info);
    const Eigen::VectorXd e = m - res.gyro_bias(a) * ones;
    res.gyro_chi_square += e.dot(llt.solve(e));
  }
  res.gyro_dof = int(3 * (n - 1));
}

/// The offsets the Jacobian J (columns: roll, pitch, yaw, then the rest) leaves in its null
/// space: columns scaled to unit norm, singular values below 1e-7 of the largest.
void observability(const Eigen::MatrixXd& J, MountingResult& res) {
  Eigen::MatrixXd Js = J;
  for (int c = 0; c < Js.cols(); ++c) {
    const double nrm = Js.col(c).norm();
    if (nrm > 0.0) Js.col(c) /= nrm;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeFullV);
  const Eigen::VectorXd s = svd.singularValues();
  const Eigen::MatrixXd& V = svd.matrixV();
  for (int k = 0; k < 3; ++k) res.observable[k] = true;
  const double smax = s.size() ? s(0) : 0.0;
  for (int j = 0; j < V.cols(); ++j) {
    const double sj = j < s.size() ? s(j) : 0.0;
    if (sj > 1e-7 * smax) continue;
    for (int k = 0; k < 3; ++k)
      if (std::fabs(V(k, j)) > 1e-3) res.observable[k] = false;
  }
}

void explain_unobservable(const std::vector<RestWindow>& w, MountingResult& res) {
  if (w.size() == 1)
    res.problems.push_back(
        "one rest pose cannot separate the mounting from the ground's tilt (nor show a yaw "
        "offset): add windows (a known or level ground, the same slope driven both ways)");
  if (!res.observable[0] || !res.observable[1])
    res.problems.push_back(
        "the mounting roll/pitch offsets are not observable: no window has a known tilt "
        "(level, known) and no plane is driven both ways (reverse); the offsets add to the "
        "ground's unknown tilt");
  if (!res.observable[2])
    res.problems.push_back(
        "the mounting yaw offset is not observable: at rest on level ground or on ground of "
        "unknown tilt a yaw offset turns the readings about gravity; it needs a window of known "
        "non-level tilt (known:PITCH:ROLL) or the fall line of a slope driven both ways "
        "(fall-line, then reverse)");
}

}  // namespace

const char* to_string(RestGround g) noexcept {
  switch (g) {
    case RestGround::level:
      return "level";
    case RestGround::known:
      return "known";
    case RestGround::fall_line:
      return "fall-line";
    case RestGround::free:
      return "free";
    case RestGround::reverse:
      return "reverse";
    case RestGround::same:
      return "same";
  }
  return "unknown";
}

void MountingOptions::validate() const {
  auto need = [](bool ok, const char* field, const char* why) {
    if (!ok) throw std::invalid_argument(std::string("MountingOptions.") + field + ": " + why);
  };
  need(std::isfinite(block_seconds) && block_seconds > 0.0, "block_seconds",
       "must be finite and > 0 [s]");
  need(std::isfinite(min_window_seconds) && min_window_seconds >= 2.0 * block_seconds,
       "min_window_seconds", "must be finite and >= 2 block_seconds [s]");
  need(std::isfinite(gyro_bias_random_walk) && gyro_bias_random_walk >= 0.0,
       "gyro_bias_random_walk", "must be finite and >= 0 [rad/s/sqrt(s)]");
  need(confidence > 0.5 && confidence < 1.0, "confidence", "must be in (0.5, 1)");
  need(std::isfinite(max_offset_standard_error) && max_offset_standard_error > 0.0,
       "max_offset_standard_error", "must be finite and > 0 [rad]");
  need(max_iterations >= 1, "max_iterations", "must be >= 1");
}

RestWindow parse_rest_window(const std::string& text) {
  std::vector<std::string> part;
  std::size_t from = 0;
  while (true) {
    const std::size_t c = text.find(':', from);
    part.push_back(text.substr(from, c == std::string::npos ? std::string::npos : c - from));
    if (c == std::string::npos) break;
    from = c + 1;
  }
  const std::string usage =
      "'" + text +
      "': expected T0:T1:GROUND with GROUND level | known:PITCH_DEG:ROLL_DEG | fall-line | free "
      "| reverse:K | same:K";
  auto number = [&](const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
      throw std::invalid_argument(usage + " ('" + s + "' is not a number)");
    return v;
  };
  if (part.size() < 3) throw std::invalid_argument(usage);
  RestWindow w;
  w.start = number(part[0]);
  w.end = number(part[1]);
  const std::string& g = part[2];
  const std::size_t extra = part.size() - 3;
  if (g == "level" && extra == 0) {
    w.ground = RestGround::level;
  } else if (g == "fall-line" && extra == 0) {
    w.ground = RestGround::fall_line;
  } else if (g == "free" && extra == 0) {
    w.ground = RestGround::free;
  } else if (g == "known" && extra == 2) {
    w.ground = RestGround::known;
    w.pitch = number(part[3]) * kPi / 180.0;
    w.roll = number(part[4]) * kPi / 180.0;
  } else if ((g == "reverse" || g == "same") && extra == 1) {
    w.ground = g == "reverse" ? RestGround::reverse : RestGround::same;
    const double k = number(part[3]);
    if (!(k >= 1.0 && k <= 1e6 && k == std::floor(k)))
      throw std::invalid_argument(usage + " (K must be a window number >= 1)");
    w.other = int(k) - 1;
  } else {
    throw std::invalid_argument(usage);
  }
  return w;
}

MountingResult calibrate_mounting(const ImuRecording& rec, const std::vector<RestWindow>& windows,
                                  const MountingOptions& options) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  if (rec.samples.size() < 2 || !(rec.period > 0.0))
    throw std::invalid_argument(rec.file + ": a recording with a sample period is needed");
  Prepared p = prepare(rec, windows, options);
  MountingResult res;
  const std::size_t n = windows.size();
  std::vector<Eigen::Vector3d> mf(n), mr(n);
  for (std::size_t i = 0; i < n; ++i) mf[i] = p.fits[i].mean_force, mr[i] = p.fits[i].mean_rate;
  res.accel_block_std = pooled_block_std(p.force_blocks, mf);
  res.gyro_block_std = pooled_block_std(p.rate_blocks, mr);
  fit_gyro_bias(p, rec, options, res);

  // Accelerometer part: offsets, |g| and the unknown tilts of the root windows.
  double offsets[3] = {0.0, 0.0, 0.0};
  double gravity = 0.0;
  for (const Eigen::Vector3d& f : mf) gravity += f.norm() / double(n);
  std::vector<std::array<double, 2>> tilt(n, {0.0, 0.0});  // root windows: (roll, pitch) or (pitch)
  ceres::Problem problem;
  problem.AddParameterBlock(offsets, 3);
  problem.AddParameterBlock(&gravity, 1);
  std::vector<double*> blocks = {offsets, &gravity};
  std::vector<int> block_size = {3, 1};
  for (std::size_t i = 0; i < n; ++i) {
    const auto [root, sign] = root_of(windows, i);
    const RestWindow& r = windows[root];
    const Eigen::Vector3d se = res.accel_block_std / std::sqrt(double(p.fits[i].blocks));
    const double roll0 = r.ground == RestGround::known ? r.roll : 0.0;
    const double pitch0 = r.ground == RestGround::known ? r.pitch : 0.0;
    if (i == root && (r.ground == RestGround::free || r.ground == RestGround::fall_line)) {
      // Start from the window's own reading (as if aligned).
      const Eigen::Vector3d& f = mf[i];
      const double pitch = std::atan2(f.x(), std::sqrt(f.y() * f.y() + f.z() * f.z()));
      if (r.ground == RestGround::free) {
        tilt[i] = {std::atan2(f.y(), f.z()), pitch};
        problem.AddParameterBlock(tilt[i].data(), 2);
        block_size.push_back(2);
      } else {
        tilt[i] = {pitch, 0.0};
        problem.AddParameterBlock(tilt[i].data(), 1);
        block_size.push_back(1);
      }
      blocks.push_back(tilt[i].data());
    }
    if (r.ground == RestGround::free) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<AccelResidual<2>, 3, 3, 1, 2>(
              new AccelResidual<2>{mf[i], se, sign, 0.0, 0.0}),
          nullptr, offsets, &gravity, tilt[root].data());
    } else if (r.ground == RestGround::fall_line) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<AccelResidual<1>, 3, 3, 1, 1>(
              new AccelResidual<1>{mf[i], se, sign, 0.0, 0.0}),
          nullptr, offsets, &gravity, tilt[root].data());
    } else {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AccelResidual<0>, 3, 3, 1>(
                                   new AccelResidual<0>{mf[i], se, sign, roll0, pitch0}),
                               nullptr, offsets, &gravity);
    }
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.iterations = int(summary.iterations.size());
  res.converged = summary.termination_type == ceres::CONVERGENCE;
  if (!res.converged) res.problems.push_back("the optimiser did not converge: " +
                                             summary.BriefReport());
  for (int k = 0; k < 3; ++k) res.offsets(k) = offsets[k];
  res.gravity = gravity;

  // Residuals and Jacobian at the optimum: chi-square, observability.
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, &cost, &residuals, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  observability(J, res);
  res.accel_chi_square = 2.0 * cost;
  res.accel_dof = int(3 * n) - int(J.cols());
  for (std::size_t i = 0; i < n; ++i) {
    WindowFit& f = p.fits[i];
    for (int k = 0; k < 3; ++k) f.chi_square += residuals[3 * i + k] * residuals[3 * i + k];
    const auto [root, sign] = root_of(windows, i);
    const RestWindow& r = windows[root];
    const double roll = r.ground == RestGround::known  ? r.roll
                        : r.ground == RestGround::free ? tilt[root][0]
                                                       : 0.0;
    const double pitch = r.ground == RestGround::known       ? r.pitch
                         : r.ground == RestGround::free      ? tilt[root][1]
                         : r.ground == RestGround::fall_line ? tilt[root][0]
                                                             : 0.0;
    f.roll = sign * roll;
    f.pitch = sign * pitch;
  }
  res.windows = p.fits;

  const double inf = std::numeric_limits<double>::infinity();
  const bool all_observable = res.observable[0] && res.observable[1] && res.observable[2];
  if (all_observable) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance cov(co);
    const std::vector<std::pair<const double*, const double*>> pairs = {
        {offsets, offsets}, {&gravity, &gravity}};
    if (cov.Compute(pairs, &problem)) {
      double c[9], cg = 0.0;
      cov.GetCovarianceBlock(offsets, offsets, c);
      cov.GetCovarianceBlock(&gravity, &gravity, &cg);
      res.offsets_covariance = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c);
      res.se_offsets = res.offsets_covariance.diagonal().cwiseSqrt();
      res.se_gravity = std::sqrt(cg);
    } else {
      res.se_offsets.setConstant(inf);
      res.se_gravity = inf;
      res.problems.push_back("ceres::Covariance failed: the Jacobian is rank deficient");
    }
  } else {
    res.se_offsets.setConstant(inf);
    res.se_gravity = inf;
    explain_unobservable(windows, res);
  }
  for (int k = 0; k < 3; ++k) {
    static const char* const kName[3] = {"roll", "pitch", "yaw"};
    if (std::isfinite(res.se_offsets(k)) && res.se_offsets(k) > options.max_offset_standard_error)
      res.problems.push_back(std::string("the mounting ") + kName[k] +
                             " offset is poorly determined: standard error " +
                             deg(res.se_offsets(k)) + " > " +
                             deg(options.max_offset_standard_error) +
                             " (longer windows, a steeper slope)");
  }
  res.identified = res.problems.empty();

  // Consistency: each residual chi-square below its upper quantile.
  res.accel_chi_square_bound =
      res.accel_dof > 0 ? chi_square_quantile(options.confidence, res.accel_dof) : 0.0;
  res.gyro_chi_square_bound =
      res.gyro_dof > 0 ? chi_square_quantile(options.confidence, res.gyro_dof) : 0.0;
  const bool accel_ok = res.accel_dof > 0 && res.accel_chi_square <= res.accel_chi_square_bound;
  const bool gyro_ok = res.gyro_dof > 0 && res.gyro_chi_square <= res.gyro_chi_square_bound;
  res.consistent = accel_ok && gyro_ok;
  if (res.accel_dof <= 0)
    res.warnings.push_back("the accelerometer fit has no redundancy (dof " +
                           std::to_string(res.accel_dof) +
                           "): its consistency cannot be checked; add windows");
  else if (!accel_ok) {
    std::size_t worst = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (res.windows[i].chi_square > res.windows[worst].chi_square) worst = i;
    res.warnings.push_back(
        "the accelerometer residuals are inconsistent with the model: chi-square " +
        fmt(res.accel_chi_square) + " > " + fmt(res.accel_chi_square_bound) + " (" +
        std::to_string(res.accel_dof) + " dof, " + fmt(100.0 * options.confidence) +
        "%); largest share " + window_name(worst) + " (" + fmt(res.windows[worst].chi_square) +
        "): the mounting changed, a window is not at rest, or its ground is not as declared");
  }
  if (res.gyro_dof > 0 && !gyro_ok)
    res.warnings.push_back("the gyro residuals are inconsistent with one bias: chi-square " +
                           fmt(res.gyro_chi_square) + " > " + fmt(res.gyro_chi_square_bound) +
                           " (" + std::to_string(res.gyro_dof) +
                           " dof): a window turns, or the bias drifts (--gyro-bias-random-walk)");
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace calibration
}  // namespace lpv_tracker
