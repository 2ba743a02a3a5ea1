// The README's library example, built against the installed package by the install_consumer
// test: the paper's LPV controller tracks a line up a 30 deg slope from a pose offset, on the
// tilted kinematic model of eq. (5). Returns 0 when the final errors are small.
#include <cmath>
#include <cstdio>
#include <lpv_tracker/lpv_tracker.hpp>

int main() {
  namespace lt = lpv_tracker;
  lt::ReferenceTrajectoryConfig<double> path;
  path.segments = {lt::Segment<double>::line(4.0, 0.3),          // 4 m at 0.3 m/s
                   lt::Segment<double>::arc(1.0, M_PI / 2, 0.3),  // quarter turn left, r = 1 m
                   lt::Segment<double>::line(3.0, 0.4)};
  const lt::ReferenceTrajectory<double> reference(path);

  const lt::LpvController<double> controller(lt::GainSchedule<double>{});  // paper's eq. (26)
  const double slope = M_PI / 6, dt = 0.01;
  lt::TiltedPose<double> robot{-0.2, 0.1, 0.0, 0.1};  // start 0.2 m behind, 0.1 m left, 0.1 rad
  lt::ControlResult<double> u;
  for (double t = 0; t < reference.duration(); t += dt) {
    u = controller.compute(lt::planar(robot), reference.evaluate(t), slope);  // theta_hat = slope
    robot = lt::step_tilted(robot, u.command, slope, dt);                      // eq. (5)
  }
  std::printf("final errors e1 %.4f m, e2 %.4f m, e3 %.4f rad, status %u\n", u.error(0),
              u.error(1), u.error(2), unsigned(u.status.bits()));
  return u.error.cwiseAbs().maxCoeff() < 0.01 ? 0 : 1;
}
