// Maximum-likelihood calibration of the pitch filter (pitch_calibration.hpp) with Ceres:
// GradientProblem + AutoDiffFirstOrderFunction over InnovationNegLogLikelihood, i.e. the
// core's KalmanPitchFilter<ceres::Jet<double, 3>>.
#include "lpv_tracker/calibration/pitch_calibration.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "lpv_tracker/calibration/innovation_likelihood.hpp"

namespace lpv_tracker {
namespace calibration {
namespace {

using Vec3 = Eigen::Vector3d;

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The likelihood in scaled coordinates p = scale .* z (a diagonal preconditioner for L-BFGS:
// log R, log q are O(1), b_0 is O(1e-2) rad/s with a much steeper curvature).
struct ScaledLikelihood {
  const InnovationNegLogLikelihood* nll;
  Vec3 scale;
  template <typename T>
  bool operator()(const T* z, T* cost) const {
    T p[kNumPitchParams];
    for (int i = 0; i < kNumPitchParams; ++i) p[i] = z[i] * T(scale(i));
    return (*nll)(p, cost);
  }
};

// Cost and exact gradient (AutoDiff) in the unscaled parameters p.
bool evaluate(const ceres::FirstOrderFunction& f, const Vec3& p, double* cost, Vec3* grad) {
  return f.Evaluate(p.data(), cost, grad ? grad->data() : nullptr);
}

// Hessian by central differences of the exact gradient, steps h [per parameter], symmetrised.
bool numeric_hessian(const ceres::FirstOrderFunction& f, const Vec3& p, const Vec3& h,
                     Eigen::Matrix3d* H) {
  for (int i = 0; i < 3; ++i) {
    Vec3 pp = p, pm = p, gp, gm;
    double c;
    pp(i) += h(i);
    pm(i) -= h(i);
    if (!evaluate(f, pp, &c, &gp) || !evaluate(f, pm, &c, &gm)) return false;
    H->col(i) = (gp - gm) / (2.0 * h(i));
  }
  *H = 0.5 * (*H + H->transpose()).eval();
  return H->allFinite();
}

}  // namespace

void CalibrationOptions::validate() const {
  auto need = [](bool ok, const char* field, const char* why) {
    if (!ok) throw std::invalid_argument(std::string("CalibrationOptions.") + field + ": " + why);
  };
  need(std::isfinite(initial_r) && initial_r >= 0.0, "initial_r",
       "must be finite and >= 0 (0: from the data) [rad^2]");
  need(std::isfinite(initial_q) && initial_q > 0.0, "initial_q", "must be finite and > 0");
  need(std::isfinite(p0_bias) && p0_bias > 0.0, "p0_bias", "must be finite and > 0");
  need(std::isfinite(min_specific_force) && min_specific_force >= 0.0, "min_specific_force",
       "must be finite and >= 0 [m/s^2]");
  need(max_iterations >= 1, "max_iterations", "must be >= 1");
  need(std::isfinite(max_log_standard_error) && max_log_standard_error > 0.0,
       "max_log_standard_error", "must be finite and > 0");
  need(std::isfinite(max_bias_standard_error) && max_bias_standard_error > 0.0,
       "max_bias_standard_error", "must be finite and > 0 [rad/s]");
  need(whiteness_lags >= 1, "whiteness_lags", "must be >= 1");
}

std::vector<PitchEstimate<double>> run_filter(const ImuRecording& rec,
                                              const KalmanPitchConfig<double>& config) {
  std::vector<PitchEstimate<double>> out;
  out.reserve(rec.samples.size());
  const ImuSequence seq{rec.samples.data(), rec.samples.size(), rec.period};
  run_kalman_filter(config, seq,
                    [&](std::size_t, const PitchEstimate<double>& e,
                        const KalmanPitchFilter<double>&) { out.push_back(e); });
  return out;
}

namespace {

/// Start point (log R0, log q0, b0): R0 from the first differences
/// d_k = theta_a,k - theta_a,k-1 - Ts omega_k (Var d ~ 2 R when the gyro is good), b_0 from the
/// mean gyro rate minus the accelerometer pitch slope over the first <= 10 s.
Vec3 start_point(const ImuRecording& rec, const CalibrationOptions& options, double* r0_out) {
  const std::size_t n = rec.samples.size();
  const double Ts = rec.period;
  std::vector<double> d;
  d.reserve(n);
  double prev = accelerometer_pitch(rec.samples[0].specific_force);
  double mean_w = 0.0;
  const std::size_t window = std::max<std::size_t>(2, std::min(n, std::size_t(10.0 / Ts) + 1));
  for (std::size_t k = 1; k < n; ++k) {
    const double th = accelerometer_pitch(rec.samples[k].specific_force);
    const double w = paper_pitch_rate(rec.samples[k]);
    d.push_back(th - prev - Ts * w);
    prev = th;
    if (k < window) mean_w += w / double(window - 1);
  }
  double mean_d = 0.0, var_d = 0.0;
  for (double v : d) mean_d += v / double(d.size());
  for (double v : d) var_d += (v - mean_d) * (v - mean_d) / double(d.size());
  const double r0 = options.initial_r > 0.0 ? options.initial_r : std::max(var_d / 2.0, 1e-12);
  const double slope = (accelerometer_pitch(rec.samples[window - 1].specific_force) -
                        accelerometer_pitch(rec.samples[0].specific_force)) /
                       (double(window - 1) * Ts);
  *r0_out = r0;
  return Vec3(std::log(r0), std::log(options.initial_q), mean_w - slope);
}

/// L-BFGS from p in coordinates preconditioned by 1 / sqrt of the start Hessian's diagonal
/// (fallback 1); returns the minimiser and the scale, counts iterations into res.
Vec3 minimise(const ceres::FirstOrderFunction& f, const InnovationNegLogLikelihood& nll, Vec3 p,
              const CalibrationOptions& options, Vec3* scale_out, CalibrationResult& res) {
  Eigen::Matrix3d H0;
  Vec3 scale = Vec3::Ones();
  if (numeric_hessian(f, p, Vec3(1e-4, 1e-4, 1e-6), &H0))
    for (int i = 0; i < 3; ++i)
      if (H0(i, i) > 0.0) scale(i) = 1.0 / std::sqrt(H0(i, i));

  ceres::GradientProblem problem(
      new ceres::AutoDiffFirstOrderFunction<ScaledLikelihood, kNumPitchParams>(
          new ScaledLikelihood{&nll, scale}));
  ceres::GradientProblemSolver::Options so;
  so.line_search_direction_type = ceres::LBFGS;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-13;
  so.gradient_tolerance = 1e-9;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  Vec3 z = p.cwiseQuotient(scale);
  ceres::Solve(so, problem, z.data(), &summary);
  p = z.cwiseProduct(scale);
  res.iterations = int(summary.iterations.size());
  res.solver_report = summary.BriefReport();
  *scale_out = scale;
  return p;
}

/// Newton polish on the numeric Hessian of the exact gradient (a few steps, only downhill);
/// then cost, grad and the Hessian H at the optimum (false when H is not available).
bool newton_polish(const ceres::FirstOrderFunction& f, const Vec3& scale, const std::string& file,
                   Vec3& p, double& cost, Vec3& grad, Eigen::Matrix3d& H,
                   CalibrationResult& res) {
  const Vec3 h = 1e-3 * scale;
  for (int it = 0; it < 4; ++it) {
    if (!evaluate(f, p, &cost, &grad) || !numeric_hessian(f, p, h, &H)) break;
    Eigen::LLT<Eigen::Matrix3d> llt(H);
    if (llt.info() != Eigen::Success) break;
    const Vec3 step = -llt.solve(grad);
    if (-grad.dot(step) < 1e-12) break;  // Newton decrement: nothing left to gain [nats]
    double c_new;
    Vec3 g_new;
    if (!evaluate(f, p + step, &c_new, &g_new) || !(c_new <= cost)) break;
    p += step;
    ++res.iterations;
  }
  if (!evaluate(f, p, &cost, &grad))
    throw std::runtime_error(file + ": the likelihood is not finite at the optimum");
  return numeric_hessian(f, p, h, &H);
}

/// Identification: a positive definite Hessian and small standard errors of the logs; fills
/// the covariance, standard errors, converged, problems and identified.
void identify(const Eigen::Matrix3d& H, bool have_h, const Vec3& grad,
              const CalibrationOptions& options, CalibrationResult& res) {
  bool pd = false;
  if (have_h) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(H);
    pd = es.info() == Eigen::Success && es.eigenvalues().minCoeff() > 0.0;
  }
  double decrement = std::numeric_limits<double>::infinity();
  if (pd) {
    res.covariance = H.inverse();
    res.covariance = 0.5 * (res.covariance + res.covariance.transpose()).eval();
    res.se_log_r = std::sqrt(res.covariance(kLogR, kLogR));
    res.se_log_q = std::sqrt(res.covariance(kLogQ, kLogQ));
    res.se_initial_bias = std::sqrt(res.covariance(kInitialBias, kInitialBias));
    res.se_r = res.r * res.se_log_r;  // delta method: d R = R d log R
    res.se_q = res.q * res.se_log_q;
    decrement = grad.dot(res.covariance * grad);
  } else {
    const double inf = std::numeric_limits<double>::infinity();
    res.se_log_r = res.se_log_q = res.se_initial_bias = res.se_r = res.se_q = inf;
  }
  res.converged = pd && decrement < 1e-6;
  if (!res.converged)
    res.problems.push_back("the optimiser did not reach a minimum (" + res.solver_report + ")");
  if (!pd)
    res.problems.push_back(
        "the log-likelihood is flat or not concave at the estimate (Hessian not positive "
        "definite): the recording does not separate the process noise q from the "
        "accelerometer noise R");
  if (pd && res.se_log_q > options.max_log_standard_error)
    res.problems.push_back("q is not identified: standard error of log q = " + fmt(res.se_log_q) +
                           " (q = " + fmt(res.q) + " known only to a factor " +
                           fmt(std::exp(res.se_log_q)) +
                           "); the recording does not separate q from R (too short, or no "
                           "gyro noise/bias drift to see)");
  if (pd && res.se_log_r > options.max_log_standard_error)
    res.problems.push_back("R is not identified: standard error of log R = " + fmt(res.se_log_r) +
                           " (R = " + fmt(res.r) + " rad^2)");
  if (pd && res.se_initial_bias > options.max_bias_standard_error)
    res.problems.push_back("the initial gyro bias is not identified: standard error " +
                           fmt(res.se_initial_bias) + " rad/s (b0 = " + fmt(res.initial_bias) +
                           " rad/s, q = " + fmt(res.q) +
                           "); record with the robot at rest or at constant speed");
  res.identified = res.problems.empty();
}

/// NIS of the fitted filter with its chi-square 95% bounds (1 dof per innovation) and the
/// Ljung-Box whiteness test of the normalised innovations; warnings when they fail.
void check_innovations(const ImuRecording& rec, const KalmanPitchConfig<double>& base,
                       const CalibrationOptions& options, CalibrationResult& res) {
  const std::size_t n = rec.samples.size();
  double nis_sum = 0.0;
  std::size_t used = 0;
  std::vector<double> zn;  // normalised innovations nu / sqrt(S)
  zn.reserve(n);
  for (const PitchEstimate<double>& e : run_filter(rec, res.apply_to(base))) {
    if (e.status != EstimatorStatus::ok) continue;
    nis_sum += nis(e.innovation, e.innovation_variance);
    zn.push_back(e.innovation / std::sqrt(e.innovation_variance));
    ++used;
  }
  // Ljung-Box: Q = N (N + 2) sum_j rho_j^2 / (N - j) ~ chi-square(lags) for white innovations.
  const std::size_t lags = std::size_t(options.whiteness_lags);
  if (zn.size() > 2 * lags) {
    const double N = double(zn.size());
    double mean = 0.0, c0 = 0.0;
    for (double v : zn) mean += v / N;
    for (double v : zn) c0 += (v - mean) * (v - mean);
    double Q = 0.0;
    for (std::size_t j = 1; j <= lags; ++j) {
      double cj = 0.0;
      for (std::size_t k = j; k < zn.size(); ++k) cj += (zn[k] - mean) * (zn[k - j] - mean);
      const double rho = c0 > 0.0 ? cj / c0 : 0.0;
      Q += rho * rho / (N - double(j));
    }
    res.ljung_box = N * (N + 2.0) * Q;
    res.ljung_box_bound = chi_square_quantile(0.95, double(lags));
    res.innovations_white = res.ljung_box <= res.ljung_box_bound;
    if (!res.innovations_white)
      res.warnings.push_back(
          "the innovations are not white (Ljung-Box " + fmt(res.ljung_box) + " > " +
          fmt(res.ljung_box_bound) + " over " + std::to_string(lags) +
          " lags): the accelerometer pitch error is not white noise in this recording (the "
          "robot's accelerations?); R and q are the best fit of the filter's model, not noise "
          "figures");
  }
  res.innovations = used;
  res.nis_mean = used ? nis_sum / double(used) : 0.0;
  if (used) {
    res.nis_bounds = average_chi_square_bounds(1.0, used, 0.95);
    res.nis_consistent = res.nis_bounds.contains(res.nis_mean);
  }
  if (used && !res.nis_consistent)
    res.warnings.push_back("mean NIS " + fmt(res.nis_mean) + " is outside its 95% bounds [" +
                           fmt(res.nis_bounds.lower) + ", " + fmt(res.nis_bounds.upper) +
                           "]: the innovations do not fit the filter's model (e.g. the robot's "
                           "accelerations colour the accelerometer pitch)");
}

}  // namespace

CalibrationResult calibrate_pitch_filter(const ImuRecording& rec,
                                         const CalibrationOptions& options) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = rec.samples.size();
  if (n < 3) throw std::invalid_argument(rec.file + ": a calibration needs at least 3 samples");
  if (!(rec.period > 0.0) || !std::isfinite(rec.period))
    throw std::invalid_argument(rec.file + ": the sample period must be finite and > 0");
  const double Ts = rec.period;
  double r0 = 0.0;
  Vec3 p = start_point(rec, options, &r0);

  KalmanPitchConfig<double> base;
  base.p0_bias = options.p0_bias;
  base.min_specific_force = options.min_specific_force;
  base.init_pitch_from_accel = true;
  const ImuSequence seq{rec.samples.data(), n, Ts};
  const InnovationNegLogLikelihood nll(seq, base);
  // The exact gradient in p: KalmanPitchFilter<ceres::Jet<double, 3>>.
  const ceres::AutoDiffFirstOrderFunction<InnovationNegLogLikelihood, kNumPitchParams> f(
      new InnovationNegLogLikelihood(nll));

  CalibrationResult res;
  res.samples = n;
  res.period = Ts;
  res.duration = Ts * double(n - 1);
  double cost = 0.0;
  Vec3 grad;
  if (!evaluate(f, p, &cost, &grad))
    throw std::invalid_argument(rec.file +
                                ": the filter's likelihood is not finite at the start point "
                                "(R0 = " +
                                fmt(r0) + " rad^2)");

  Vec3 scale;
  p = minimise(f, nll, p, options, &scale, res);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  const bool have_h = newton_polish(f, scale, rec.file, p, cost, grad, H, res);

  res.r = std::exp(p(kLogR));
  res.q = std::exp(p(kLogQ));
  res.initial_bias = p(kInitialBias);
  res.log_likelihood = -cost;
  res.gradient_norm = grad.cwiseAbs().maxCoeff();
  res.hessian = H;

  identify(H, have_h, grad, options, res);
  check_innovations(rec, base, options, res);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace calibration
}  // namespace lpv_tracker
