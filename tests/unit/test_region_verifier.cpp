#include <complex>

#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

// The paper's published gain, eq. (26), in the paper's region for p in [0.2, 0.5], omega_r = 0.
TEST(RegionVerifier, PaperGainLiesInPaperRegion) {
  const GainSchedule<double> g;
  VerificationGrid<double> grid;  // p in [0.2, 0.5], omega_r = 0
  grid.n_p = 301;
  grid.n_omega = 1;
  const auto rep = verify_region(g, DRegion<double>::paper(), grid);
  EXPECT_TRUE(rep.strip_ok) << rep.max_real;
  EXPECT_TRUE(rep.disk_ok) << rep.max_modulus;
  EXPECT_TRUE(rep.cone_ok) << rep.max_angle_deg;
  EXPECT_TRUE(rep.ok());
  EXPECT_EQ(rep.points, 301);
  // Analytic figures: with omega_r = 0 the poles are -2.85 and the roots of
  // s^2 + k12(p) s + p k11(p) = 0, k11 = 41.54 - 4.37 p, k12 = 4.66 + 7.38 p.
  // Worst real part at p = 0.2: (-6.136 + sqrt(6.136^2 - 4 * 8.1332)) / 2.
  const double k12 = 4.66 + 7.38 * 0.2, c = 0.2 * (41.54 - 4.37 * 0.2);
  EXPECT_NEAR(rep.max_real, (-k12 + std::sqrt(k12 * k12 - 4 * c)) / 2, 1e-9);
  EXPECT_NEAR(rep.worst_real_at.p, 0.2, 1e-12);
  // Worst modulus and angle at p = 0.5 (complex pair): |s| = sqrt(p k11), angle from -Re.
  const double k12b = 4.66 + 7.38 * 0.5, cb = 0.5 * (41.54 - 4.37 * 0.5);
  EXPECT_NEAR(rep.max_modulus, std::sqrt(cb), 1e-9);
  EXPECT_NEAR(rep.worst_modulus_at.p, 0.5, 1e-12);
  const double re = -k12b / 2, im = std::sqrt(cb - re * re);
  EXPECT_NEAR(rep.max_angle_deg, std::atan2(im, -re) * 180 / pi<double>(), 1e-7);
  EXPECT_NEAR(rep.worst_angle_at.p, 0.5, 1e-12);
}

TEST(RegionVerifier, ReportsViolationOfSmallerDisk) {
  DRegion<double> region = DRegion<double>::paper();
  region.disk_r = 4.0;
  VerificationGrid<double> grid;
  grid.n_omega = 1;
  const auto rep = verify_region(GainSchedule<double>{}, region, grid);
  EXPECT_FALSE(rep.disk_ok);
  EXPECT_FALSE(rep.ok());
  EXPECT_TRUE(rep.strip_ok);
  EXPECT_TRUE(rep.cone_ok);
  EXPECT_GT(rep.max_modulus, 4.0);
}

TEST(RegionVerifier, StripAndConeViolationsAreDetected) {
  VerificationGrid<double> grid;
  grid.n_omega = 1;
  DRegion<double> strip;
  strip.strip_h = -2.0;  // the slowest pole is about -1.94
  EXPECT_FALSE(verify_region(GainSchedule<double>{}, strip, grid).strip_ok);
  DRegion<double> cone;
  cone.cone_deg = 15.0;  // the pair at p = 0.5 sits at about 19.7 deg
  EXPECT_FALSE(verify_region(GainSchedule<double>{}, cone, grid).cone_ok);
  DRegion<double> none;  // no constraint: figures only, all ok
  EXPECT_TRUE(verify_region(GainSchedule<double>{}, none, grid).ok());
}

TEST(RegionVerifier, FiguresMatchEigenvaluesOnAGridWithOmega) {
  // Brute-force reference on a (p, omega_r) grid with std::complex roots from EigenSolver.
  const GainSchedule<double> g;
  VerificationGrid<double> grid;
  grid.omega_r_min = -0.6;
  grid.omega_r_max = 0.6;
  grid.n_p = 7;
  grid.n_omega = 5;
  const auto rep = verify_region(g, DRegion<double>::paper(), grid);
  EXPECT_EQ(rep.points, 35);
  double worst_re = -1e9, worst_mod = 0, worst_ang = 0;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j) {
      const double p = 0.2 + 0.3 * i / 6.0, w = -0.6 + 1.2 * j / 4.0;
      Eigen::EigenSolver<Matrix3<double>> es(closed_loop_matrix(p, w, g.at(p).K));
      for (int k = 0; k < 3; ++k) {
        const std::complex<double> l = es.eigenvalues()(k);
        worst_re = std::max(worst_re, l.real());
        worst_mod = std::max(worst_mod, std::abs(l));
        worst_ang = std::max(worst_ang, std::atan2(std::abs(l.imag()), -l.real()) * 180 / M_PI);
      }
    }
  EXPECT_NEAR(rep.max_real, worst_re, 1e-9);
  EXPECT_NEAR(rep.max_modulus, worst_mod, 1e-9);
  EXPECT_NEAR(rep.max_angle_deg, worst_ang, 1e-7);
}

TEST(RegionVerifier, DegenerateRangeIsOnePoint) {
  VerificationGrid<double> grid;  // omega_r_min == omega_r_max == 0, n_omega = 21
  grid.n_p = 11;
  EXPECT_EQ(verify_region(GainSchedule<double>{}, DRegion<double>{}, grid).points, 11);
  grid.p_min = grid.p_max = 0.35;  // a single operating point (the linear design)
  const auto rep = verify_region(GainSchedule<double>{}, DRegion<double>{}, grid);
  EXPECT_EQ(rep.points, 1);
  EXPECT_NEAR(rep.worst_real_at.p, 0.35, 1e-15);
}

TEST(RegionVerifier, UnstablePoleAngleExceedsNinetyDegrees) {
  GainSchedule<double> g;
  g.K0.setZero();
  g.K1.setZero();
  g.K0(0, 0) = -1.0;  // e1' = +e1: unstable real pole at +1
  VerificationGrid<double> grid;
  grid.n_omega = 1;
  const auto rep = verify_region(g, DRegion<double>::paper(), grid);
  EXPECT_NEAR(rep.max_real, 1.0, 1e-12);
  EXPECT_NEAR(rep.max_angle_deg, 180.0, 1e-9);
  EXPECT_FALSE(rep.ok());
}

TEST(RegionVerifier, InvalidRegionAndGridThrow) {
  DRegion<double> r;
  r.strip_h = 0.5;
  EXPECT_THROW(verify_region(GainSchedule<double>{}, r, VerificationGrid<double>{}),
               std::invalid_argument);
  r = DRegion<double>{};
  r.cone_deg = 95;
  EXPECT_THROW(r.validate(), std::invalid_argument);
  VerificationGrid<double> grid;
  grid.n_p = 1;
  EXPECT_THROW(grid.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace lpv_tracker::test
