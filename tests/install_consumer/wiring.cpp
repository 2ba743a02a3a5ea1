// lpv_tracker::wiring alone, run from PREFIX/bin (installed next to the library, as an app
// would be): its default gain file is the installed copy (not the source tree's), the controller
// built from it runs. LPV_TRACKER_CONFIG_DIR_INSTALLED is lpv_tracker_CONFIG_DIR.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "check.hpp"
#include "lpv_tracker/sim/wiring.hpp"

int main() {
  namespace lt = lpv_tracker;
  namespace fs = std::filesystem;
  const fs::path installed = fs::path(LPV_TRACKER_CONFIG_DIR_INSTALLED) / "gains";
  const std::string lpv = lt::sim::default_gain_file(lt::sim::ControllerKind::lpv);
  const std::string linear = lt::sim::default_gain_file(lt::sim::ControllerKind::linear);
  std::printf("wiring: default gain files %s, %s\n", lpv.c_str(), linear.c_str());
  CHECK(fs::exists(lpv) && fs::equivalent(lpv, installed / "paper.yaml"), "lpv default %s",
        lpv.c_str());
  CHECK(fs::exists(linear) && fs::equivalent(linear, installed / "linear.yaml"),
        "linear default %s", linear.c_str());
  CHECK(fs::equivalent(lt::sim::default_polytope_gain_file(), installed / "paper.yaml"),
        "polytope default %s", lt::sim::default_polytope_gain_file().c_str());

  lt::sim::ControllerChoice choice;  // lpv with the default gain file
  const lt::sim::ControllerSpec spec = lt::sim::load_controller_spec(choice);
  CHECK(fs::equivalent(spec.gains_file, installed / "paper.yaml"), "%s", spec.gains_file.c_str());
  const auto controller = lt::sim::make_controller(spec);
  lt::ReferenceSample<double> ref;  // at the origin heading +x at 0.3 m/s
  ref.v_r0 = 0.3;
  const auto u = controller->compute({-0.1, 0.05, 0.0}, ref, 0.1);
  CHECK(std::isfinite(u.command.v) && std::isfinite(u.command.omega) && u.command.v > 0,
        "command v %g omega %g", u.command.v, u.command.omega);
  CHECK(lt::sim::parse_controller_kind("linear") == lt::sim::ControllerKind::linear, "parse");
  std::printf("wiring: lpv command v %.3f m/s, omega %.3f rad/s\n", u.command.v, u.command.omega);
  return 0;
}
