// lpv_tracker::sim alone: the closed loop on the ODE plant runs 2 s of the installed short_test
// scenario with the installed paper gains, and tracks (finite rows, small errors).
#include <cmath>
#include <cstdio>
#include <string>

#include "check.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"

int main() {
  namespace lt = lpv_tracker;
  const std::string config = LPV_TRACKER_CONFIG_DIR_INSTALLED;
  const lt::io::Scenario scenario =
      lt::io::load_scenario_file(config + "/scenarios/short_test.yaml");
  lt::sim::ClosedLoopOptions options;
  options.gains = lt::io::load_gain_file(config + "/gains/paper.yaml").schedule;
  options.kalman.r = std::pow(0.15 / 9.81, 2);  // the scenarios' accelerometer noise, eq. (25)
  lt::sim::ClosedLoop loop(scenario, options);
  lt::sim::TraceRow row;
  while (loop.time() < 2.0 && !loop.finished()) {
    row = loop.step();
    CHECK(std::isfinite(row.x) && std::isfinite(row.v_cmd) && std::isfinite(row.theta_hat),
          "non-finite row at t = %g", row.t);
  }
  CHECK(loop.steps() > 10, "steps %llu", (unsigned long long)loop.steps());
  CHECK(std::hypot(row.e1, row.e2) < 0.2, "errors e1 %g e2 %g m", row.e1, row.e2);
  std::printf("sim: %llu steps to t = %.2f s, e1 %.4f m, e2 %.4f m\n",
              (unsigned long long)loop.steps(), loop.time(), row.e1, row.e2);
  return 0;
}
