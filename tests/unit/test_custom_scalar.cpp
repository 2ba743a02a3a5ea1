// The Kalman filter, the controllers and the kinematics instantiated with a minimal
// forward-mode dual number that has NO implicit conversion from double: a hidden double
// literal in the templated maths would not compile. This stands in for ceres::Jet (used by the
// prediction-error calibration) and checks the derivative it carries.
#include <random>
#include <vector>

#include "test_support.hpp"

namespace dual_test {

struct Dual {
  double a = 0.0;  // value
  double d = 0.0;  // derivative
  Dual() = default;
  explicit Dual(double v, double dv = 0.0) : a(v), d(dv) {}
  Dual& operator+=(const Dual& o) {
    a += o.a, d += o.d;
    return *this;
  }
  Dual& operator-=(const Dual& o) {
    a -= o.a, d -= o.d;
    return *this;
  }
  Dual& operator*=(const Dual& o) {
    *this = *this * o;
    return *this;
  }
  Dual& operator/=(const Dual& o) {
    *this = *this / o;
    return *this;
  }
  friend Dual operator+(Dual x, const Dual& y) { return x += y; }
  friend Dual operator-(Dual x, const Dual& y) { return x -= y; }
  friend Dual operator-(const Dual& x) { return Dual(-x.a, -x.d); }
  friend Dual operator*(const Dual& x, const Dual& y) {
    return Dual(x.a * y.a, x.d * y.a + x.a * y.d);
  }
  friend Dual operator/(const Dual& x, const Dual& y) {
    return Dual(x.a / y.a, (x.d * y.a - x.a * y.d) / (y.a * y.a));
  }
  friend bool operator<(const Dual& x, const Dual& y) { return x.a < y.a; }
  friend bool operator>(const Dual& x, const Dual& y) { return x.a > y.a; }
  friend bool operator<=(const Dual& x, const Dual& y) { return x.a <= y.a; }
  friend bool operator>=(const Dual& x, const Dual& y) { return x.a >= y.a; }
  friend bool operator==(const Dual& x, const Dual& y) { return x.a == y.a; }
  friend bool operator!=(const Dual& x, const Dual& y) { return x.a != y.a; }
};
inline Dual sqrt(const Dual& x) {
  const double s = std::sqrt(x.a);
  return Dual(s, x.d / (2.0 * s));
}
inline Dual sin(const Dual& x) {
  return Dual(std::sin(x.a), std::cos(x.a) * x.d);
}
inline Dual cos(const Dual& x) {
  return Dual(std::cos(x.a), -std::sin(x.a) * x.d);
}
inline Dual abs(const Dual& x) {
  return x.a < 0 ? -x : x;
}
inline Dual ceil(const Dual& x) {
  return Dual(std::ceil(x.a), 0.0);
}
inline Dual atan2(const Dual& y, const Dual& x) {
  const double r2 = x.a * x.a + y.a * y.a;
  return Dual(std::atan2(y.a, x.a), (x.a * y.d - y.a * x.d) / r2);
}
inline bool isfinite(const Dual& x) {
  return std::isfinite(x.a) && std::isfinite(x.d);
}

}  // namespace dual_test

namespace Eigen {
template <>
struct NumTraits<dual_test::Dual> : GenericNumTraits<dual_test::Dual> {
  using Real = dual_test::Dual;
  using NonInteger = dual_test::Dual;
  using Nested = dual_test::Dual;
  using Literal = dual_test::Dual;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2,
    AddCost = 4,
    MulCost = 8
  };
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real dummy_precision() { return Real(1e-12); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static int digits10() { return std::numeric_limits<double>::digits10; }
};
}  // namespace Eigen

namespace lpv_tracker::test {
namespace {

using dual_test::Dual;

// Negative log-likelihood of the innovations (what a prediction-error calibration minimises)
// and its derivative with respect to R, carried by the dual number, against finite differences.
TEST(CustomScalar, KalmanFilterCarriesDerivativeOfLikelihood) {
  std::mt19937 rng(5u);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double dt = 0.01;
  std::vector<ImuSample<double>> stream;
  for (int k = 0; k < 400; ++k) {
    const double th = 0.2 * std::sin(0.7 * k * dt);
    ImuSample<double> m;
    m.specific_force << 9.81 * std::sin(th) + 0.2 * n01(rng), 0.2 * n01(rng),
        9.81 * std::cos(th) + 0.2 * n01(rng);
    m.angular_rate.y() = -0.14 * std::cos(0.7 * k * dt) + 0.01 + 0.005 * n01(rng);
    stream.push_back(m);
  }
  auto nll_double = [&](double r) {
    KalmanPitchConfig<double> c;
    c.r = r;
    KalmanPitchFilter<double> kf(c);
    double j = 0;
    for (const auto& m : stream) {
      const auto e = kf.update(m, dt);
      if (e.status == EstimatorStatus::ok)
        j += std::log(e.innovation_variance) + e.innovation * e.innovation / e.innovation_variance;
    }
    return j;
  };
  const double r0 = 4e-4;
  KalmanPitchConfig<Dual> c;
  c.r = Dual(r0, 1.0);  // seed d/dR
  KalmanPitchFilter<Dual> kf(c);
  Dual j(0.0);
  for (const auto& m : stream) {
    ImuSample<Dual> md;
    for (int i = 0; i < 3; ++i) {
      md.specific_force(i) = Dual(m.specific_force(i));
      md.angular_rate(i) = Dual(m.angular_rate(i));
    }
    const auto e = kf.update(md, Dual(dt));
    if (e.status == EstimatorStatus::ok) {
      const Dual log_s(std::log(e.innovation_variance.a),
                       e.innovation_variance.d / e.innovation_variance.a);
      j += log_s + e.innovation * e.innovation / e.innovation_variance;
    }
  }
  const double h = 1e-9;
  const double fd = (nll_double(r0 + h) - nll_double(r0 - h)) / (2 * h);
  EXPECT_NEAR(j.a, nll_double(r0), 1e-9 * std::abs(j.a));
  EXPECT_NEAR(j.d, fd, 1e-4 * std::abs(fd));
}

TEST(CustomScalar, ControllersKinematicsAndAnglesInstantiate) {
  const LpvController<Dual> lpv;
  const NonlinearController<Dual> nl;
  const LinearController<Dual> lin(paper_K0<Dual>());
  const Pose2<Dual> pose{Dual(0.0), Dual(0.1, 1.0), Dual(0.05)};  // d/dy
  ReferenceSample<Dual> ref;
  ref.x = Dual(0.2);
  ref.v_r0 = Dual(0.3);
  ref.omega_r = Dual(0.1);
  for (const TrackingController<Dual>* c :
       std::vector<const TrackingController<Dual>*>{&lpv, &nl, &lin}) {
    const auto r = c->compute(pose, ref, Dual(0.2));
    EXPECT_TRUE(r.valid()) << c->name();
    EXPECT_TRUE(isfinite(r.command.v) && isfinite(r.command.omega));
    // d e2 / d y = -cos(psi) (robot moves left -> reference relatively to the right).
    EXPECT_NEAR(r.error(1).d, -std::cos(0.05), 1e-12) << c->name();
  }
  const TiltedPose<Dual> p =
      step_tilted(TiltedPose<Dual>{}, Command<Dual>{Dual(0.3), Dual(0.2)}, Dual(0.1), Dual(0.01));
  EXPECT_GT(p.x.a, 0.0);
  EXPECT_NEAR(wrap_angle(Dual(4.0)).a, 4.0 - 2 * pi<double>(), 1e-12);
}

}  // namespace
}  // namespace lpv_tracker::test
