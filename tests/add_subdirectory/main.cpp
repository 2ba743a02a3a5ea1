// The parent project's program: the paper's gain file through lpv_tracker::io, one LPV step
// with it through the core. Returns 0 when the command is finite and the gains are the paper's.
#include <cmath>
#include <cstdio>

#include <lpv_tracker/io/gain_file.hpp>
#include <lpv_tracker/lpv_tracker.hpp>

int main() {
  namespace lt = lpv_tracker;
  const lt::io::GainFile file = lt::io::load_gain_file(LPV_TRACKER_CONFIG "/gains/paper.yaml");
  const lt::LpvController<double> controller(file.schedule);
  lt::ReferenceSample<double> ref;
  ref.v_r0 = 0.3;  // [m/s] along +x from the origin
  const lt::ControlResult<double> u = controller.compute({-0.1, 0.05, 0.0}, ref, 0.1);
  std::printf("parent: K0(0,0) %.3f, command v %.3f m/s omega %.3f rad/s\n", file.schedule.K0(0, 0),
              u.command.v, u.command.omega);
  const bool ok = std::isfinite(u.command.v) && std::isfinite(u.command.omega) &&
                  u.command.v > 0 && file.schedule.K0.isApprox(lt::paper_K0<double>(), 1e-3);
  return ok ? 0 : 1;
}
