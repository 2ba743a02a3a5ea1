// Tests of the strict gain-file loader (src/io/gain_file.cpp): the shipped files load, verify,
// and agree with the figures tools/lpv_synth.py wrote; every malformed-file kind is rejected
// with "FILE: KEY: reason"; failing gains are refused unless allowed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "lpv_tracker/io/gain_file.hpp"
#include "text_file.hpp"

namespace fs = std::filesystem;
using lpv_tracker::io::ConfigError;
using lpv_tracker::io::GainFile;
using lpv_tracker::io::GainLoadOptions;
using lpv_tracker::io::GainVerificationError;
using lpv_tracker::io::load_gain_file;
using lpv_tracker::test::read_text;
using lpv_tracker::test::replaced;

namespace {

/// Python figures vs C++ figures on the same grid [-] (relative).
constexpr double kFigureRelTol = 1e-6;

std::string gains_dir() {
  return std::string(LPV_TRACKER_SOURCE_DIR) + "/config/gains/";
}

// A minimal valid file: the paper's gain and region.
const char* const kValid =
    "source: published\n"
    "p_min: 0.2\n"
    "p_max: 0.5\n"
    "K0: [[2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]\n"
    "K1: [[0.0, 0.0, 0.0], [0.0, -4.37, 7.38]]\n"
    "region: {strip_h: -1.7, disk_r: 5.0, cone_deg: 25.0}\n"
    "omega_range: [0.0, 0.0]\n"
    "certificate: null\n";

class GainFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string templ = (fs::temp_directory_path() / "lpv_gain_file_XXXXXX").string();
    ASSERT_NE(::mkdtemp(templ.data()), nullptr);
    dir_ = templ;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text, const std::string& name = "gain.yaml") {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  /// Loads `text` and expects a ConfigError whose what() is exactly "FILE: KEY: reason-prefix...".
  void expect_error(const std::string& text, const std::string& key, const std::string& reason) {
    const std::string path = write(text);
    try {
      load_gain_file(path);
      FAIL() << "no error for key " << key;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.key(), key) << e.what();
      const std::string prefix = path + ": " + (key.empty() ? "" : key + ": ") + reason;
      EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what() << "\nwanted " << prefix;
    }
  }

  fs::path dir_;
};

void expect_rel_near(double a, double b, const char* what) {
  EXPECT_LE(std::abs(a - b), kFigureRelTol * std::max(std::abs(a), std::abs(b))) << what;
}

}  // namespace

// ------------------------------------------------------------------------ shipped files
TEST(GainFileShipped, EachLoadsVerifiesAndAgreesWithThePythonFigures) {
  for (const char* name : {"paper.yaml", "paper_lpv.yaml", "paper_lpv_omega.yaml", "linear.yaml"}) {
    SCOPED_TRACE(name);
    const GainFile g = load_gain_file(gains_dir() + name);
    EXPECT_TRUE(g.verified());
    EXPECT_NO_THROW(g.schedule.validate());
    ASSERT_TRUE(g.recorded.has_value());
    // Same grid as the tool, so the same figures (eigenvalues of 3x3 matrices, two libraries).
    EXPECT_EQ(g.grid.n_p, g.recorded->n_p);
    EXPECT_EQ(g.grid.n_omega, g.recorded->n_omega);
    EXPECT_EQ(g.report.points, g.recorded->n_p * g.recorded->n_omega);
    expect_rel_near(g.report.max_real, g.recorded->worst_real_part, "worst real part");
    expect_rel_near(g.report.max_modulus, g.recorded->worst_modulus, "worst modulus");
    if (g.recorded->worst_angle_deg == 0.0)  // all poles real: both sides exactly 0
      EXPECT_EQ(g.report.max_angle_deg, 0.0);
    else
      expect_rel_near(g.report.max_angle_deg, g.recorded->worst_angle_deg, "worst angle");
  }
}

TEST(GainFileShipped, SlopeAwareFileLoadsVerifiesAndAgreesWithThePythonFigures) {
  const GainFile g = load_gain_file(gains_dir() + "slope_lpv.yaml");
  ASSERT_TRUE(g.slope.has_value());
  EXPECT_TRUE(g.verified());
  EXPECT_TRUE(g.schedule.slope_aware);
  EXPECT_EQ(g.slope->theta_max_deg, 30.0);
  EXPECT_EQ(g.slope->omega_command, lpv_tracker::OmegaCommand::body_rate);
  EXPECT_NEAR(g.schedule.cos_theta_min, std::cos(30.0 * M_PI / 180.0), 1e-15);
  EXPECT_GT(g.schedule.K2.cwiseAbs().maxCoeff(), 1.0);
  ASSERT_TRUE(g.recorded.has_value());
  EXPECT_EQ(g.report.points, g.recorded->n_p * g.recorded->n_omega * g.slope->n_theta);
  expect_rel_near(g.report.max_real, g.recorded->worst_real_part, "worst real part");
  expect_rel_near(g.report.max_modulus, g.recorded->worst_modulus, "worst modulus");
  expect_rel_near(g.report.max_angle_deg, g.recorded->worst_angle_deg, "worst angle");
  // The paper's region on every slope |theta| <= 30 deg.
  EXPECT_LT(g.report.max_real, -1.7);
  EXPECT_LT(g.report.max_modulus, 5.0);
  EXPECT_LT(g.report.max_angle_deg, 25.0);
  ASSERT_TRUE(g.certificate_max_eig.has_value());
  EXPECT_LT(*g.certificate_max_eig, 0.0);
  // The same certificate with the slope range widened to 50 deg no longer proves it.
  lpv_tracker::io::SlopeSection wider = *g.slope;
  wider.theta_max_deg = 50.0;
  EXPECT_GT(lpv_tracker::io::slope_certificate_max_eigenvalue(
                *g.certificate, g.region, g.schedule.p_min, g.schedule.p_max, 0.0, 0.0, wider),
            0.0);
}

TEST(GainFileShipped, OneParameterFilesHaveNoSlopeSection) {
  for (const char* name : {"paper.yaml", "paper_lpv.yaml", "paper_lpv_omega.yaml", "linear.yaml"}) {
    const GainFile g = load_gain_file(gains_dir() + name);
    EXPECT_FALSE(g.slope.has_value()) << name;
    EXPECT_FALSE(g.schedule.slope_aware) << name;
  }
}

TEST(GainFileShipped, PaperFileHoldsThePublishedGain) {
  const GainFile g = load_gain_file(gains_dir() + "paper.yaml");
  EXPECT_EQ(g.source, "published");
  EXPECT_FALSE(g.certificate.has_value());
  EXPECT_TRUE(g.schedule.K0 == lpv_tracker::paper_K0<double>());
  EXPECT_TRUE(g.schedule.K1 == lpv_tracker::paper_K1<double>());
  EXPECT_EQ(g.schedule.p_min, 0.2);
  EXPECT_EQ(g.schedule.p_max, 0.5);
  EXPECT_EQ(*g.region.strip_h, -1.7);
  EXPECT_EQ(*g.region.disk_r, 5.0);
  EXPECT_EQ(*g.region.cone_deg, 25.0);
  ASSERT_TRUE(g.recorded->ts.has_value());
  EXPECT_LT(*g.recorded->discrete_spectral_radius, 1.0);
}

TEST(GainFileShipped, LinearFileIsAFixedGain) {
  const GainFile g = load_gain_file(gains_dir() + "linear.yaml");
  EXPECT_EQ(g.schedule.p_min, g.schedule.p_max);
  EXPECT_TRUE(g.schedule.K1.isZero(0.0));
  EXPECT_EQ(g.grid.n_p, 1);
  // Clamped outside its single point: the same gain at every speed.
  EXPECT_TRUE(g.schedule.at(0.2).K == g.schedule.K0);
  EXPECT_TRUE(g.schedule.at(0.5).K == g.schedule.K0);
}

TEST(GainFileShipped, CertificatesReproduceTheGainAndProveTheRegion) {
  for (const char* name : {"paper_lpv.yaml", "paper_lpv_omega.yaml", "linear.yaml"}) {
    SCOPED_TRACE(name);
    const GainFile g = load_gain_file(gains_dir() + name);
    ASSERT_TRUE(g.certificate.has_value());
    ASSERT_TRUE(g.certificate_max_eig.has_value());
    EXPECT_LT(*g.certificate_max_eig, 0.0);
    const auto& c = *g.certificate;
    for (const double p :
         {g.schedule.p_min, 0.5 * (g.schedule.p_min + g.schedule.p_max), g.schedule.p_max}) {
      const lpv_tracker::Matrix23<double> residual = g.schedule.at(p).K * c.W - (c.Y0 + p * c.Y1);
      EXPECT_LE(residual.cwiseAbs().maxCoeff(), 1e-9 * c.Y0.cwiseAbs().maxCoeff()) << "p = " << p;
    }
  }
}

TEST(GainFileShipped, OmegaRangeIsReadAndCoveredByTheGrid) {
  const GainFile g = load_gain_file(gains_dir() + "paper_lpv_omega.yaml");
  EXPECT_EQ(g.omega_r_min, -0.5);
  EXPECT_EQ(g.omega_r_max, 0.5);
  EXPECT_EQ(g.grid.n_omega, 21);
  EXPECT_EQ(g.grid.omega_r_min, -0.5);
  EXPECT_EQ(g.grid.omega_r_max, 0.5);
  EXPECT_EQ(g.objective, "feasibility");
  EXPECT_EQ(g.solver_name, "CLARABEL");
}

// ------------------------------------------------------------------------ malformed files
TEST_F(GainFileTest, ValidMinimalFileLoads) {
  const GainFile g = load_gain_file(write(kValid));
  EXPECT_TRUE(g.verified());
  EXPECT_FALSE(g.recorded.has_value());
  EXPECT_EQ(g.grid.n_p, 101);  // default grid without a verification block
  EXPECT_EQ(g.grid.n_omega, 1);
}

TEST_F(GainFileTest, MissingTopLevelKey) {
  expect_error(replaced(kValid, "K1: [[0.0, 0.0, 0.0], [0.0, -4.37, 7.38]]\n", ""), "K1",
               "missing key");
}

TEST_F(GainFileTest, UnknownTopLevelKey) {
  expect_error(std::string(kValid) + "K2: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\n", "K2",
               "unknown key");
}

TEST_F(GainFileTest, UnknownNestedKey) {
  expect_error(replaced(kValid, "cone_deg: 25.0}", "cone_deg: 25.0, radius: 3}"), "region.radius",
               "unknown key");
}

TEST_F(GainFileTest, MissingRegionKey) {
  expect_error(replaced(kValid, "disk_r: 5.0, ", ""), "region.disk_r", "missing key");
}

TEST_F(GainFileTest, DuplicateKey) {
  expect_error(std::string(kValid) + "p_min: 0.3\n", "p_min", "duplicate key");
}

TEST_F(GainFileTest, WrongNumberOfRows) {
  expect_error(
      replaced(kValid, "K0: [[2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]", "K0: [[2.85, 0.0, 0.0]]"),
      "K0", "expected a 2x3 nested list");
}

TEST_F(GainFileTest, WrongNumberOfColumns) {
  expect_error(replaced(kValid, "[0.0, 41.54, 4.66]", "[0.0, 41.54]"), "K0[1]",
               "expected a list of 3 numbers");
}

TEST_F(GainFileTest, MatrixGivenAsScalar) {
  expect_error(replaced(kValid, "K1: [[0.0, 0.0, 0.0], [0.0, -4.37, 7.38]]", "K1: 0.0"), "K1",
               "expected a 2x3 nested list");
}

TEST_F(GainFileTest, NonFiniteNumber) {
  const std::string text = replaced(kValid, "41.54, 4.66", "41.54, .nan");
  const std::string path = write(text);
  try {
    load_gain_file(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": K0[1][2]: not a finite number");
  }
  expect_error(replaced(kValid, "p_max: 0.5", "p_max: .inf"), "p_max", "not a finite number");
}

TEST_F(GainFileTest, NotANumber) {
  expect_error(replaced(kValid, "K1: [[0.0,", "K1: [[abc,"), "K1[0][0]", "expected a number");
  expect_error(replaced(kValid, "K0: [[2.85,", "K0: [[\"2.85\","), "K0[0][0]", "expected a number");
  expect_error(replaced(kValid, "p_min: 0.2", "p_min: true"), "p_min", "expected a number");
  expect_error(replaced(kValid, "p_min: 0.2", "p_min: null"), "p_min", "expected a number");
}

TEST_F(GainFileTest, PminGreaterThanPmax) {
  expect_error(replaced(kValid, "p_min: 0.2", "p_min: 0.6"), "p_max", "p_min = 0.6 > p_max = 0.5");
}

TEST_F(GainFileTest, InvalidRegionValues) {
  expect_error(replaced(kValid, "strip_h: -1.7", "strip_h: 1.7"), "region.strip_h",
               "must be finite and < 0");
  expect_error(replaced(kValid, "disk_r: 5.0", "disk_r: 0.0"), "region.disk_r",
               "must be finite and > 0");
  expect_error(replaced(kValid, "cone_deg: 25.0", "cone_deg: 90.0"), "region.cone_deg",
               "must be in (0, 90)");
}

TEST_F(GainFileTest, EmptyRegion) {
  expect_error(replaced(kValid, "{strip_h: -1.7, disk_r: 5.0, cone_deg: 25.0}",
                        "{strip_h: null, disk_r: null, cone_deg: null}"),
               "region", "give at least one");
}

TEST_F(GainFileTest, BadOmegaRange) {
  expect_error(replaced(kValid, "omega_range: [0.0, 0.0]", "omega_range: [0.0]"), "omega_range",
               "expected a list of 2 numbers");
  expect_error(replaced(kValid, "omega_range: [0.0, 0.0]", "omega_range: [0.5, -0.5]"),
               "omega_range", "min > max");
}

TEST_F(GainFileTest, BadVerificationBlock) {
  const std::string ver =
      "verification: {n_p: 1.5, n_omega: 1, worst_real_part: -1.9, worst_modulus: 4.4,"
      " worst_angle_deg: 19.7, ts: null, discrete_spectral_radius: null}\n";
  expect_error(std::string(kValid) + ver, "verification.n_p", "expected an integer");
  expect_error(std::string(kValid) + replaced(ver, "n_p: 1.5", "n_p: 0"), "verification.n_p",
               "must be >= 1");
  expect_error(
      std::string(kValid) + replaced(replaced(ver, "n_p: 1.5", "n_p: 101"), "ts: null", "ts: 0.02"),
      "verification.discrete_spectral_radius", "must be given exactly when ts is");
}

TEST_F(GainFileTest, NotYaml) {
  expect_error("p_min: [0.2\n", "", "not valid YAML");
}

TEST_F(GainFileTest, TopLevelNotAMapping) {
  expect_error("- 1\n- 2\n", "", "expected a YAML mapping at the top level");
}

TEST_F(GainFileTest, MissingFile) {
  const std::string path = (dir_ / "absent.yaml").string();
  try {
    load_gain_file(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open the file: No such file or directory");
  }
}

TEST_F(GainFileTest, CertificateThatDoesNotMatchTheGain) {
  const std::string text = read_text(gains_dir() + "paper_lpv.yaml");
  const auto y0 = text.find("  Y0: [[");
  ASSERT_NE(y0, std::string::npos);
  std::string bad = text;
  bad.replace(y0, 8, "  Y0: [[1.0e+4, ");  // a 4th number in row 0: a shape error
  expect_error(bad, "certificate.Y0[0]", "expected a list of 3 numbers");
  // Keep the shape, change the value: K0 W != Y0.
  const auto end = text.find(',', y0);
  std::string wrong = text;
  wrong.replace(y0, end - y0, "  Y0: [[1.0e+4");
  expect_error(wrong, "certificate.Y0", "does not match the gain (K0 W != Y0)");
}

TEST_F(GainFileTest, SlopeGainWithAScheduledVRowIsRefused) {
  // D(theta) B K scales the v row by cos(theta): a v row in K2 adds cos^2(theta) K2, which
  // the affine LMIs do not cover (design.md 3.10), so the loader refuses it.
  const std::string text = read_text(gains_dir() + "slope_lpv.yaml");
  const std::string k2 = "K2: [[0.0, 0.0, 0.0]";
  ASSERT_NE(text.find(k2), std::string::npos);
  expect_error(replaced(text, k2, "K2: [[0.0, 0.5, 0.0]"), "slope.K2",
               "row 0 (the v row) must be zero: only omega is scheduled on cos(theta)");
  const std::string y2 = "Y2: [[0.0, 0.0, 0.0]";
  ASSERT_NE(text.find(y2), std::string::npos);
  expect_error(replaced(text, y2, "Y2: [[1.0e-9, 0.0, 0.0]"), "slope.Y2",
               "row 0 (the v row) must be zero, as K2's (Y2 = K2 W)");
}

TEST(GainFileCertificate, SlopeCertificateWithAVRowInY2CertifiesNothing) {
  const GainFile g = load_gain_file(gains_dir() + "slope_lpv.yaml");
  ASSERT_TRUE(g.certificate && g.slope);
  lpv_tracker::io::GainCertificate c = *g.certificate;
  auto max_eig = [&] {
    return lpv_tracker::io::slope_certificate_max_eigenvalue(
        c, g.region, g.schedule.p_min, g.schedule.p_max, g.omega_r_min, g.omega_r_max, *g.slope);
  };
  EXPECT_LT(max_eig(), 0.0);
  c.Y2(0, 1) = 1e-9;  // however small: c^2 Y2.row(0) is not affine in cos(theta)
  EXPECT_EQ(max_eig(), std::numeric_limits<double>::infinity());
}

TEST_F(GainFileTest, CertificateWNotPositiveDefinite) {
  std::string text = kValid;
  text = replaced(text, "certificate: null\n",
                  "certificate:\n"
                  "  W: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]\n"
                  "  Y0: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\n"
                  "  Y1: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\n");
  expect_error(text, "certificate.W", "not positive definite");
}

// ------------------------------------------------------------------------ re-verification
TEST_F(GainFileTest, GainFailingItsRegionIsRefusedUnlessAllowed) {
  // The paper's gain reaches |lambda| = 4.436 1/s at p = 0.5: a disk of radius 4 fails.
  const std::string path = write(replaced(kValid, "disk_r: 5.0", "disk_r: 4.0"));
  try {
    load_gain_file(path);
    FAIL() << "no error";
  } catch (const GainVerificationError& e) {
    EXPECT_EQ(e.key(), "region");
    EXPECT_NE(std::string(e.what()).find("disk: max |lambda| = 4.43593 >= r = 4"),
              std::string::npos)
        << e.what();
  }
  GainLoadOptions allow;
  allow.allow_unverified = true;
  const GainFile g = load_gain_file(path, allow);
  EXPECT_FALSE(g.verified());
  EXPECT_FALSE(g.report.disk_ok);
  EXPECT_TRUE(g.report.strip_ok && g.report.cone_ok && g.stable);
  EXPECT_NEAR(g.report.max_modulus, 4.43593282, 1e-7);
}

TEST_F(GainFileTest, UnstableGainIsRefusedEvenForADiskOnlyRegion) {
  // K = 0 leaves the poles of A(p, 0) at 0: no disk alone can catch that; neither can K < 0.
  std::string text = replaced(kValid, "K0: [[2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]",
                              "K0: [[-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]");
  text = replaced(text, "K1: [[0.0, 0.0, 0.0], [0.0, -4.37, 7.38]]",
                  "K1: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]");
  text = replaced(text, "{strip_h: -1.7, disk_r: 5.0, cone_deg: 25.0}",
                  "{strip_h: null, disk_r: 100.0, cone_deg: null}");
  const std::string path = write(text);
  try {
    load_gain_file(path);
    FAIL() << "no error";
  } catch (const GainVerificationError& e) {
    EXPECT_NE(std::string(e.what()).find("unstable: max Re = 1"), std::string::npos) << e.what();
  }
}

TEST_F(GainFileTest, CertificateForAnotherRegionIsRefused) {
  // paper_lpv's poles satisfy Re < -1.9 on the grid (worst -1.966), but its certificate was
  // solved for h = -1.7 and does not prove h = -1.9.
  const std::string path =
      write(replaced(read_text(gains_dir() + "paper_lpv.yaml"), "strip_h: -1.7", "strip_h: -1.9"));
  try {
    load_gain_file(path);
    FAIL() << "no error";
  } catch (const GainVerificationError& e) {
    EXPECT_EQ(e.key(), "certificate") << e.what();
  }
  GainLoadOptions allow;
  allow.allow_unverified = true;
  const GainFile g = load_gain_file(path, allow);
  EXPECT_TRUE(g.report.ok());
  EXPECT_GE(*g.certificate_max_eig, 0.0);
}

TEST_F(GainFileTest, GridOptionsOverrideTheFile) {
  GainLoadOptions opt;
  opt.n_p = 11;
  const GainFile g = load_gain_file(gains_dir() + "paper_lpv_omega.yaml", opt);
  EXPECT_EQ(g.grid.n_p, 11);
  EXPECT_EQ(g.grid.n_omega, 21);
  EXPECT_EQ(g.report.points, 11 * 21);
  opt.n_p = -1;
  EXPECT_THROW(load_gain_file(gains_dir() + "paper.yaml", opt), std::invalid_argument);
}

TEST(GainFileCertificate, MaxEigenvalueMatchesAHandComputedStripLmi) {
  // Certificate W = I, Y0 = K0 (paper), Y1 = 0 at the single vertex p = 0.2, omega_r = 0, strip
  // h = -1: the only LMI is M + M^T + 2 I with M = A(0.2, 0) - B K0, next to -lambda_min(W) = -1.
  lpv_tracker::io::GainCertificate c;
  c.Y0 = lpv_tracker::paper_K0<double>();
  lpv_tracker::DRegion<double> strip_only;
  strip_only.strip_h = -1.0;
  const double got = lpv_tracker::io::certificate_max_eigenvalue(c, strip_only, 0.2, 0.2, 0, 0);
  const lpv_tracker::Matrix3<double> M =
      lpv_tracker::linearised_A(0.2, 0.0) - lpv_tracker::linearised_B<double>() * c.Y0;
  const lpv_tracker::Matrix3<double> S =
      M + M.transpose() + 2.0 * lpv_tracker::Matrix3<double>::Identity();
  Eigen::SelfAdjointEigenSolver<lpv_tracker::Matrix3<double>> es(S);
  EXPECT_NEAR(got, std::max(es.eigenvalues().maxCoeff(), -1.0), 1e-12);
  // W = I is no Lyapunov certificate here: the (e2, e3) block [[2, 0.2 - 41.54], [.., 2 - 9.32]]
  // is indefinite although the poles do satisfy Re < -1.
  EXPECT_GT(got, 0.0);
}
