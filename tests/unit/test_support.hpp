// Shared helpers of the core unit tests. Every test file includes this header first, so that
// EIGEN_RUNTIME_NO_MALLOC is defined identically in all translation units of the executable
// (test_no_allocation.cpp relies on Eigen's malloc guard).
#pragma once

#include <atomic>
#include <cstdio>

namespace lpv_tracker::test {
/// Failed eigen_assert()s (counted, also in Release builds where NDEBUG disables Eigen's own).
inline std::atomic<int> eigen_assert_failures{0};
inline void on_eigen_assert_failure(const char* what, const char* file, int line) {
  ++eigen_assert_failures;
  std::fprintf(stderr, "eigen_assert failed: %s (%s:%d)\n", what, file, line);
}
}  // namespace lpv_tracker::test

// Active in every build type, so that Eigen's runtime malloc guard also reports in Release.
#define eigen_assert(x)       \
  ((x) ? static_cast<void>(0) \
       : ::lpv_tracker::test::on_eigen_assert_failure(#x, __FILE__, __LINE__))
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <lpv_tracker/lpv_tracker.hpp>

namespace lpv_tracker::test {

using Scalars = ::testing::Types<float, double>;

/// Loose and tight relative tolerances per scalar type.
template <typename S>
struct Tol;
template <>
struct Tol<float> {
  static constexpr float tight = 1e-5f;
  static constexpr float loose = 1e-3f;
};
template <>
struct Tol<double> {
  static constexpr double tight = 1e-12;
  static constexpr double loose = 1e-6;
};

/// Result of a closed-loop kinematic simulation.
template <typename S>
struct LoopResult {
  Vector3<S> final_error = Vector3<S>::Zero();
  S max_abs_e2_after_transient = S(0);  ///< [m]
  S rms_e2 = S(0);                      ///< [m]
  bool any_invalid = false;
  Pose2<S> final_pose{};
};

/// Closed loop: controller + eq. (5) integrated exactly (step_tilted) with pitch theta_of(t)
/// [rad] fed back as theta_hat (perfect pitch knowledge). The reference is followed for
/// duration [s] at step dt [s]; transient [s] is excluded from max_abs_e2_after_transient.
template <typename S, typename ThetaFn>
LoopResult<S> run_closed_loop(const TrackingController<S>& ctrl, const ReferenceTrajectory<S>& ref,
                              const Pose2<S>& start, ThetaFn theta_of, S duration, S dt,
                              S transient) {
  LoopResult<S> out;
  TiltedPose<S> pose{start.x, start.y, S(0), start.psi};
  double sum_e2 = 0.0;
  long n = 0;
  const long steps = static_cast<long>(std::lround(static_cast<double>(duration / dt)));
  for (long k = 0; k < steps; ++k) {
    const S t = S(k) * dt;
    const S theta = theta_of(t);
    const ReferenceSample<S> r = ref.evaluate(t);
    const ControlResult<S> c = ctrl.compute(planar(pose), r, theta);
    out.any_invalid = out.any_invalid || !c.valid();
    if (t >= transient) {
      out.max_abs_e2_after_transient =
          std::max(out.max_abs_e2_after_transient, S(std::abs(c.error(1))));
      sum_e2 += static_cast<double>(c.error(1) * c.error(1));
      ++n;
    }
    out.final_error = c.error;
    pose = step_tilted(pose, c.command, theta, dt);
  }
  out.rms_e2 = n > 0 ? S(std::sqrt(sum_e2 / static_cast<double>(n))) : S(0);
  out.final_pose = planar(pose);
  return out;
}

}  // namespace lpv_tracker::test
