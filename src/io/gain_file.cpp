// Strict gain-file loader (see include/lpv_tracker/io/gain_file.hpp).
#include "lpv_tracker/io/gain_file.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <utility>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/io/bounded_file.hpp"
#include "lpv_tracker/tracking_error.hpp"

namespace lpv_tracker {
namespace io {
namespace {

using Keys = std::initializer_list<const char*>;

const Keys kRequired = {"p_min", "p_max", "K0", "K1", "region"};
const Keys kOptional = {"source",       "omega_range", "design", "certificate",
                        "verification", "solver",      "timing", "slope"};
const Keys kSlope = {"theta_max_deg", "omega_command", "n_theta", "K2", "Y2"};
const Keys kRegion = {"strip_h", "disk_r", "cone_deg"};
const Keys kDesign = {"objective", "margin"};
const Keys kCertificate = {"W", "Y0", "Y1"};
const Keys kVerification = {"n_p",
                            "n_omega",
                            "worst_real_part",
                            "worst_modulus",
                            "worst_angle_deg",
                            "ts",
                            "discrete_spectral_radius"};
const Keys kSolver = {"name", "version"};
const Keys kTiming = {"solve_s", "verify_s"};

/// K0 W = Y0 must hold to this relative tolerance [-] for a certificate to belong to the gain.
constexpr double kCertificateRelTol = 1e-6;
/// Largest re-verification grid a file may ask for (n_p x n_omega points, ~1-30 us each, the
/// latter under sanitizers): a corrupted verification.n_p must not stall the load (a fuzzer found
/// that 101 x 4096 points take > 10 s under ASan). tools/lpv_synth.py enforces the same limit.
constexpr long long kMaxGridPoints = 100000;

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string child(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    throw ConfigError(file_, key, reason);
  }

  /// A mapping whose keys are all in required + optional, with every required key present and
  /// no key twice.
  void check_mapping(const YAML::Node& node, const std::string& key, Keys required,
                     Keys optional = {}) const {
    std::vector<std::string> allowed;
    for (const char* k : required) allowed.emplace_back(k);
    for (const char* k : optional) allowed.emplace_back(k);
    if (!node.IsMap()) {
      std::string list;
      for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
      fail(key, "expected a mapping with keys " + list);
    }
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) fail(key, "a key is not a plain name");
      const std::string k = it->first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(child(key, k), "unknown key (allowed: " + list + ")");
      }
      if (!seen.insert(k).second) fail(child(key, k), "duplicate key");
    }
    for (const char* k : required)
      if (!seen.count(k)) fail(child(key, k), "missing key");
  }

  static bool present(const YAML::Node& map, const char* key) {
    const YAML::Node n = map[key];
    return n.IsDefined() && !n.IsNull();
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a number");
    if (node.Tag() == "!") fail(key, "expected a number, got the string '" + node.Scalar() + "'");
    double x = 0;
    try {
      x = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(x)) fail(key, "not a finite number");
    return x;
  }

  std::optional<double> optional_number(const YAML::Node& node, const std::string& key) const {
    if (node.IsNull()) return std::nullopt;
    return number(node, key);
  }

  int integer(const YAML::Node& node, const std::string& key, int minimum) const {
    if (!node.IsScalar() || node.Tag() == "!") fail(key, "expected an integer");
    int v = 0;
    try {
      v = node.as<int>();
    } catch (const YAML::Exception&) {
      fail(key, "expected an integer, got '" + node.Scalar() + "'");
    }
    if (v < minimum)
      fail(key, "must be >= " + std::to_string(minimum) + ", got " + std::to_string(v));
    return v;
  }

  std::string string(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a string");
    return node.Scalar();
  }

  template <int Rows, int Cols>
  Eigen::Matrix<double, Rows, Cols> matrix(const YAML::Node& node, const std::string& key) const {
    const std::string shape = std::to_string(Rows) + "x" + std::to_string(Cols);
    if (!node.IsSequence() || node.size() != static_cast<std::size_t>(Rows))
      fail(key, "expected a " + shape + " nested list (" + std::to_string(Rows) + " rows)");
    Eigen::Matrix<double, Rows, Cols> m;
    for (int i = 0; i < Rows; ++i) {
      const std::string row_key = key + "[" + std::to_string(i) + "]";
      const YAML::Node row = node[i];
      if (!row.IsSequence() || row.size() != static_cast<std::size_t>(Cols))
        fail(row_key, "expected a list of " + std::to_string(Cols) + " numbers");
      for (int j = 0; j < Cols; ++j)
        m(i, j) = number(row[j], row_key + "[" + std::to_string(j) + "]");
    }
    return m;
  }

 private:
  std::string file_;
};

void read_region(const Reader& r, const YAML::Node& node, DRegion<double>& region) {
  r.check_mapping(node, "region", kRegion);
  region.strip_h = r.optional_number(node["strip_h"], "region.strip_h");
  region.disk_r = r.optional_number(node["disk_r"], "region.disk_r");
  region.cone_deg = r.optional_number(node["cone_deg"], "region.cone_deg");
  if (!region.strip_h && !region.disk_r && !region.cone_deg)
    r.fail("region", "give at least one of strip_h, disk_r, cone_deg (null = not imposed)");
  if (region.strip_h && !(*region.strip_h < 0))
    r.fail("region.strip_h", "must be finite and < 0 [1/s], got " + fmt(*region.strip_h));
  if (region.disk_r && !(*region.disk_r > 0))
    r.fail("region.disk_r", "must be finite and > 0 [1/s], got " + fmt(*region.disk_r));
  if (region.cone_deg && !(*region.cone_deg > 0 && *region.cone_deg < 90))
    r.fail("region.cone_deg", "must be in (0, 90) [deg], got " + fmt(*region.cone_deg));
}

std::string describe_failures(const GainFile& g) {
  const RegionReport<double>& rep = g.report;
  auto at = [&g](const OperatingPoint<double>& op) {
    if (g.slope)
      return " at v_r0 = " + fmt(op.p) + " m/s, theta = " + fmt(op.theta * 180.0 / pi<double>()) +
             " deg, omega_r = " + fmt(op.omega_r) + " rad/s";
    return " at p = " + fmt(op.p) + " m/s, omega_r = " + fmt(op.omega_r) + " rad/s";
  };
  std::vector<std::string> parts;
  if (!g.stable) parts.push_back("unstable: max Re = " + fmt(rep.max_real) + at(rep.worst_real_at));
  if (!rep.strip_ok)
    parts.push_back("strip: max Re = " + fmt(rep.max_real) + " >= h = " + fmt(*g.region.strip_h) +
                    at(rep.worst_real_at));
  if (!rep.disk_ok)
    parts.push_back("disk: max |lambda| = " + fmt(rep.max_modulus) +
                    " >= r = " + fmt(*g.region.disk_r) + at(rep.worst_modulus_at));
  if (!rep.cone_ok)
    parts.push_back("cone: max angle = " + fmt(rep.max_angle_deg) +
                    " deg >= phi = " + fmt(*g.region.cone_deg) + at(rep.worst_angle_at));
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

template <typename Derived>
double sym_max_eig(const Eigen::MatrixBase<Derived>& m) {
  using Mat = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
  const Mat s = (m + m.transpose()) / 2.0;
  Eigen::SelfAdjointEigenSolver<Mat> es(s, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

}  // namespace

void GainLoadOptions::validate() const {
  if (n_p < 0) throw std::invalid_argument("GainLoadOptions.n_p: must be >= 0 (0 = the file's)");
  if (n_omega < 0)
    throw std::invalid_argument("GainLoadOptions.n_omega: must be >= 0 (0 = the file's)");
}

namespace {

/// Largest eigenvalue of the region's LMIs, eqs. (16)-(19), for M and W.
double region_lmi_max_eig(const DRegion<double>& region, const Matrix3<double>& W,
                          const Matrix3<double>& M) {
  double worst = -std::numeric_limits<double>::infinity();
  const Matrix3<double> S = M + M.transpose();
  if (region.strip_h)
    worst = std::max(worst, sym_max_eig(S - 2.0 * *region.strip_h * W));  // eq. (17)
  if (region.cone_deg) {                                                  // eq. (18)
    const double phi = *region.cone_deg * pi<double>() / 180.0;
    Eigen::Matrix<double, 6, 6> L;
    L << std::sin(phi) * S, std::cos(phi) * (M - M.transpose()),
        std::cos(phi) * (M.transpose() - M), std::sin(phi) * S;
    worst = std::max(worst, sym_max_eig(L));
  }
  if (region.disk_r) {  // eq. (19)
    Eigen::Matrix<double, 6, 6> L;
    L << -*region.disk_r * W, M.transpose(), M, -*region.disk_r * W;
    worst = std::max(worst, sym_max_eig(L));
  }
  if (!region.strip_h && !region.cone_deg) worst = std::max(worst, sym_max_eig(S));  // eq. (16)
  return worst;
}

double minus_min_eig(const Matrix3<double>& W) {
  return -Eigen::SelfAdjointEigenSolver<Matrix3<double>>(W, Eigen::EigenvaluesOnly)
              .eigenvalues()
              .minCoeff();
}

}  // namespace

double certificate_max_eigenvalue(const GainCertificate& c, const DRegion<double>& region,
                                  double p_min, double p_max, double omega_r_min,
                                  double omega_r_max) {
  const Matrix3<double> W = (c.W + c.W.transpose()) / 2.0;
  double worst = minus_min_eig(W);
  const Matrix32<double> B = linearised_B<double>();
  for (const double p : {p_min, p_max}) {
    for (const double w : {omega_r_min, omega_r_max}) {
      const Matrix3<double> M = linearised_A(p, w) * W - B * (c.Y0 + p * c.Y1);
      worst = std::max(worst, region_lmi_max_eig(region, W, M));
    }
  }
  return worst;
}

double slope_certificate_max_eigenvalue(const GainCertificate& c, const DRegion<double>& region,
                                        double p_min, double p_max, double omega_r_min,
                                        double omega_r_max, const SlopeSection& slope) {
  // A non-zero v row of Y2 puts c^2 Y2.row(0) into row 0 of D B K W: the LMIs are then
  // quadratic in cos(theta) and no vertex check proves them. Not a certificate.
  if (!c.Y2.row(0).isZero(0.0)) return std::numeric_limits<double>::infinity();
  const Matrix3<double> W = (c.W + c.W.transpose()) / 2.0;
  double worst = minus_min_eig(W);
  // (c, d) vertices of the polytope holding (cos theta, 1 / cos theta), |theta| <= theta_max.
  const double cm = std::cos(slope.theta_max_deg * pi<double>() / 180.0);
  const bool body = slope.omega_command == OmegaCommand::body_rate;
  std::vector<std::pair<double, double>> cd = {{cm, body ? 1.0 / cm : 1.0}, {1.0, 1.0}};
  if (body) cd.emplace_back(2.0 * cm / (1.0 + cm), 2.0 / (1.0 + cm));
  for (const double p : {p_min, p_max}) {
    for (const double w : {omega_r_min, omega_r_max}) {
      for (const auto& [cv, dv] : cd) {
        const Matrix23<double> Y = c.Y0 + p * c.Y1;
        Matrix3<double> BY = Matrix3<double>::Zero();
        BY.row(0) = cv * Y.row(0);
        if (body)
          BY.row(2) = dv * Y.row(1) + c.Y2.row(1);  // d c K2 W = Y2 on the model (c d = 1)
        else
          BY.row(2) = Y.row(1) + cv * c.Y2.row(1);
        const Matrix3<double> M = linearised_A(p, body ? w * dv : w) * W - BY;
        worst = std::max(worst, region_lmi_max_eig(region, W, M));
      }
    }
  }
  return worst;
}

namespace {

/// The YAML document: a mapping with the gain file's keys. Throws ConfigError.
YAML::Node parse_document(const Reader& r, const std::string& yaml_text) {
  YAML::Node loaded;
  try {
    loaded = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    r.fail("", "not valid YAML: line " + std::to_string(e.mark.line + 1) + ", column " +
                   std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!loaded.IsMap()) r.fail("", "expected a YAML mapping at the top level");
  r.check_mapping(loaded, "", kRequired, kOptional);
  return loaded;
}

/// p_min, p_max, K0, K1 and region (the required keys).
void read_schedule(const Reader& r, const YAML::Node& doc, GainFile& g) {
  g.schedule.p_min = r.number(doc["p_min"], "p_min");
  g.schedule.p_max = r.number(doc["p_max"], "p_max");
  if (g.schedule.p_min > g.schedule.p_max)
    r.fail("p_max", "p_min = " + fmt(g.schedule.p_min) + " > p_max = " + fmt(g.schedule.p_max));
  g.schedule.K0 = r.matrix<2, 3>(doc["K0"], "K0");
  g.schedule.K1 = r.matrix<2, 3>(doc["K1"], "K1");
  read_region(r, doc["region"], g.region);
}

/// source, omega_range and design.
void read_description(const Reader& r, const YAML::Node& doc, GainFile& g) {
  if (Reader::present(doc, "source")) g.source = r.string(doc["source"], "source");
  if (Reader::present(doc, "omega_range")) {
    const YAML::Node om = doc["omega_range"];
    if (!om.IsSequence() || om.size() != 2)
      r.fail("omega_range", "expected a list of 2 numbers [min, max] [rad/s]");
    g.omega_r_min = r.number(om[0], "omega_range[0]");
    g.omega_r_max = r.number(om[1], "omega_range[1]");
    if (g.omega_r_min > g.omega_r_max) r.fail("omega_range", "min > max");
  }
  if (Reader::present(doc, "design")) {
    const YAML::Node d = doc["design"];
    r.check_mapping(d, "design", kDesign);
    g.objective = r.string(d["objective"], "design.objective");
    r.number(d["margin"], "design.margin");
  }
}

/// solver and timing (checked, informational).
void read_provenance(const Reader& r, const YAML::Node& doc, GainFile& g) {
  if (Reader::present(doc, "solver")) {
    const YAML::Node s = doc["solver"];
    r.check_mapping(s, "solver", kSolver);
    g.solver_name = r.string(s["name"], "solver.name");
    g.solver_version = r.string(s["version"], "solver.version");
  }
  if (Reader::present(doc, "timing")) {
    const YAML::Node t = doc["timing"];
    r.check_mapping(t, "timing", kTiming);
    r.optional_number(t["solve_s"], "timing.solve_s");
    r.optional_number(t["verify_s"], "timing.verify_s");
  }
}

/// certificate: W symmetric positive definite, K0 W = Y0 and K1 W = Y1 (the LMI check itself
/// runs with the re-verification).
GainCertificate read_certificate(const Reader& r, const YAML::Node& c, const GainFile& g) {
  r.check_mapping(c, "certificate", kCertificate);
  GainCertificate cert;
  cert.W = r.matrix<3, 3>(c["W"], "certificate.W");
  cert.Y0 = r.matrix<2, 3>(c["Y0"], "certificate.Y0");
  cert.Y1 = r.matrix<2, 3>(c["Y1"], "certificate.Y1");
  const double wscale = cert.W.cwiseAbs().maxCoeff();
  if ((cert.W - cert.W.transpose()).cwiseAbs().maxCoeff() > 1e-9 * wscale)
    r.fail("certificate.W", "not symmetric");
  if (Eigen::LLT<Matrix3<double>>(cert.W).info() != Eigen::Success)
    r.fail("certificate.W", "not positive definite");
  auto check_match = [&](const char* key, const char* label, const Matrix23<double>& K,
                         const Matrix23<double>& Y) {
    const double scale = std::max(Y.cwiseAbs().maxCoeff(), K.cwiseAbs().maxCoeff() * wscale);
    if ((K * cert.W - Y).cwiseAbs().maxCoeff() > kCertificateRelTol * scale)
      r.fail(key, std::string("does not match the gain (") + label + ")");
  };
  check_match("certificate.Y0", "K0 W != Y0", g.schedule.K0, cert.Y0);
  check_match("certificate.Y1", "K1 W != Y1", g.schedule.K1, cert.Y1);
  return cert;
}

/// slope: theta_max_deg in (0, 90), omega_command, n_theta >= 2, K2 and Y2 (null exactly
/// without a certificate; K2 W = Y2). Makes the schedule slope-aware.
void read_slope(const Reader& r, const YAML::Node& s, GainFile& g) {
  r.check_mapping(s, "slope", kSlope);
  SlopeSection sec;
  sec.theta_max_deg = r.number(s["theta_max_deg"], "slope.theta_max_deg");
  if (!(sec.theta_max_deg > 0 && sec.theta_max_deg < 90))
    r.fail("slope.theta_max_deg", "must be in (0, 90) [deg], got " + fmt(sec.theta_max_deg));
  const std::string cmd = r.string(s["omega_command"], "slope.omega_command");
  if (cmd == "body-rate") {
    sec.omega_command = OmegaCommand::body_rate;
  } else if (cmd == "yaw-rate") {
    sec.omega_command = OmegaCommand::yaw_rate;
  } else {
    r.fail("slope.omega_command", "must be one of body-rate, yaw-rate");
  }
  sec.n_theta = r.integer(s["n_theta"], "slope.n_theta", 2);
  // The grid reverify() uses (one value along a point range), as gain_file.py's
  // verification_grid().
  const bool p_point = g.schedule.p_min == g.schedule.p_max;
  const bool w_point = g.omega_r_min == g.omega_r_max;
  const long long n_p = p_point ? 1 : (g.recorded ? g.recorded->n_p : 101);
  const long long n_w = w_point ? 1 : (g.recorded ? g.recorded->n_omega : 21);
  if (n_p * n_w * sec.n_theta > kMaxGridPoints)
    r.fail("slope.n_theta",
           "n_p x n_omega x n_theta must be <= " + std::to_string(kMaxGridPoints));
  g.schedule.K2 = r.matrix<2, 3>(s["K2"], "slope.K2");
  // D(theta) B K scales the v row by cos(theta): a scheduled v row would add cos^2(theta) K2,
  // which the affine LMIs (and their vertex check) do not cover (docs/design.md section 3.10).
  if (!g.schedule.K2.row(0).isZero(0.0))
    r.fail("slope.K2", "row 0 (the v row) must be zero: only omega is scheduled on cos(theta) "
                       "(docs/design.md section 3.10), got " +
                           fmt(g.schedule.K2(0, 0)) + ", " + fmt(g.schedule.K2(0, 1)) + ", " +
                           fmt(g.schedule.K2(0, 2)));
  g.schedule.slope_aware = true;
  g.schedule.cos_theta_min = std::cos(sec.theta_max_deg * pi<double>() / 180.0);
  const bool has_y2 = Reader::present(s, "Y2");
  if (has_y2 != g.certificate.has_value())
    r.fail("slope.Y2", "must be given exactly when the file has a certificate");
  if (has_y2) {
    g.certificate->Y2 = r.matrix<2, 3>(s["Y2"], "slope.Y2");
    if (!g.certificate->Y2.row(0).isZero(0.0))
      r.fail("slope.Y2", "row 0 (the v row) must be zero, as K2's (Y2 = K2 W)");
    const Matrix3<double>& W = g.certificate->W;
    const double scale = std::max(g.certificate->Y2.cwiseAbs().maxCoeff(),
                                  g.schedule.K2.cwiseAbs().maxCoeff() * W.cwiseAbs().maxCoeff());
    if ((g.schedule.K2 * W - g.certificate->Y2).cwiseAbs().maxCoeff() > kCertificateRelTol * scale)
      r.fail("slope.Y2", "does not match the gain (K2 W != Y2)");
  }
  g.slope = sec;
}

/// verification: the recorded worst case and grid (bounded: kMaxGridPoints).
RecordedVerification read_verification(const Reader& r, const YAML::Node& v) {
  r.check_mapping(v, "verification", kVerification);
  RecordedVerification rec;
  rec.n_p = r.integer(v["n_p"], "verification.n_p", 1);
  rec.n_omega = r.integer(v["n_omega"], "verification.n_omega", 1);
  if (rec.n_p > kMaxGridPoints)
    r.fail("verification.n_p",
           "must be <= " + std::to_string(kMaxGridPoints) + ", got " + std::to_string(rec.n_p));
  if (static_cast<long long>(rec.n_p) * rec.n_omega > kMaxGridPoints)
    r.fail("verification.n_omega", "n_p x n_omega must be <= " + std::to_string(kMaxGridPoints) +
                                       " grid points, got " + std::to_string(rec.n_p) + " x " +
                                       std::to_string(rec.n_omega));
  rec.worst_real_part = r.number(v["worst_real_part"], "verification.worst_real_part");
  rec.worst_modulus = r.number(v["worst_modulus"], "verification.worst_modulus");
  rec.worst_angle_deg = r.number(v["worst_angle_deg"], "verification.worst_angle_deg");
  rec.ts = r.optional_number(v["ts"], "verification.ts");
  rec.discrete_spectral_radius =
      r.optional_number(v["discrete_spectral_radius"], "verification.discrete_spectral_radius");
  if (rec.ts.has_value() != rec.discrete_spectral_radius.has_value())
    r.fail("verification.discrete_spectral_radius", "must be given exactly when ts is");
  return rec;
}

/// Re-verification on the file's region and ranges (grid from the options, else the file's);
/// throws GainVerificationError unless options.allow_unverified.
void reverify(const Reader& r, const std::string& name, const GainLoadOptions& options,
              GainFile& g) {
  const bool p_point = g.schedule.p_min == g.schedule.p_max;
  const bool w_point = g.omega_r_min == g.omega_r_max;
  g.grid.p_min = g.schedule.p_min;
  g.grid.p_max = g.schedule.p_max;
  g.grid.omega_r_min = g.omega_r_min;
  g.grid.omega_r_max = g.omega_r_max;
  g.grid.n_p = options.n_p > 0 ? options.n_p : (g.recorded ? g.recorded->n_p : 101);
  g.grid.n_omega = options.n_omega > 0 ? options.n_omega : (g.recorded ? g.recorded->n_omega : 21);
  if (p_point) g.grid.n_p = 1;
  if (w_point) g.grid.n_omega = 1;
  if (!p_point && g.grid.n_p < 2) r.fail("verification.n_p", "must be >= 2 for a p range");
  if (!w_point && g.grid.n_omega < 2)
    r.fail("verification.n_omega", "must be >= 2 for an omega range");
  if (g.slope) {
    SlopeRange<double> range;
    range.theta_max = g.slope->theta_max_deg * pi<double>() / 180.0;
    range.n_theta = g.slope->n_theta;
    range.command = g.slope->omega_command;
    g.report = verify_slope_region(g.schedule, g.region, g.grid, range);
  } else {
    g.report = verify_region(g.schedule, g.region, g.grid);
  }
  g.stable = g.report.max_real < 0.0;
  if (g.certificate && g.slope)
    g.certificate_max_eig =
        slope_certificate_max_eigenvalue(*g.certificate, g.region, g.schedule.p_min,
                                         g.schedule.p_max, g.omega_r_min, g.omega_r_max, *g.slope);
  else if (g.certificate)
    g.certificate_max_eig = certificate_max_eigenvalue(
        *g.certificate, g.region, g.schedule.p_min, g.schedule.p_max, g.omega_r_min, g.omega_r_max);

  if (!options.allow_unverified) {
    if (!g.report.ok() || !g.stable)
      throw GainVerificationError(name, "region",
                                  "gain fails re-verification on a " + std::to_string(g.grid.n_p) +
                                      " x " + std::to_string(g.grid.n_omega) +
                                      (g.slope ? " x " + std::to_string(g.slope->n_theta) +
                                                     " (theta, inclined-plane model)"
                                               : std::string()) +
                                      " grid: " +
                                      describe_failures(g) + " (allow_unverified accepts it)");
    if (g.certificate_max_eig && !(*g.certificate_max_eig < 0.0))
      throw GainVerificationError(name, "certificate",
                                  "the certificate does not satisfy its LMIs (largest eigenvalue " +
                                      fmt(*g.certificate_max_eig) +
                                      " >= 0) (allow_unverified accepts it)");
  }
}

}  // namespace

GainFile parse_gain_file(const std::string& yaml_text, const std::string& name,
                         const GainLoadOptions& options) {
  options.validate();
  const Reader r(name);
  const YAML::Node doc = parse_document(r, yaml_text);  // const: lookups never insert keys
  GainFile g;
  g.path = name;
  read_schedule(r, doc, g);
  read_description(r, doc, g);
  if (Reader::present(doc, "certificate"))
    g.certificate = read_certificate(r, doc["certificate"], g);
  if (Reader::present(doc, "verification"))
    g.recorded = read_verification(r, doc["verification"]);
  read_provenance(r, doc, g);
  if (Reader::present(doc, "slope")) read_slope(r, doc["slope"], g);
  reverify(r, name, options, g);
  return g;
}

GainFile load_gain_file(const std::string& path, const GainLoadOptions& options) {
  std::string text;
  try {
    text = read_bounded_file(path, kMaxConfigFileBytes);
  } catch (const FileRefused& e) {
    throw ConfigError(path, "", e.what());
  }
  return parse_gain_file(text, path, options);
}

}  // namespace io
}  // namespace lpv_tracker
