// lpv_tracker::io alone: the installed paper gains and a scenario load, a bad file is refused
// naming it. LPV_TRACKER_CONFIG_DIR_INSTALLED is lpv_tracker_CONFIG_DIR of the package config.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "check.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"

int main() {
  namespace io = lpv_tracker::io;
  const std::string config = LPV_TRACKER_CONFIG_DIR_INSTALLED;
  const io::GainFile gains = io::load_gain_file(config + "/gains/paper.yaml");
  CHECK(gains.schedule.K0.allFinite() && gains.schedule.K0.norm() > 0, "K0 of paper.yaml");
  const io::Scenario scenario = io::load_scenario_file(config + "/scenarios/short_test.yaml");
  CHECK(scenario.duration > 0, "short_test duration %g", scenario.duration);

  const std::string bad = "consumer_bad_gains.yaml";
  std::ofstream(bad) << "K0: [1, 2]\n";
  try {
    io::load_gain_file(bad);
    CHECK(false, "a malformed gain file was accepted");
  } catch (const std::exception& e) {
    CHECK(std::string(e.what()).find(bad) != std::string::npos, "message '%s'", e.what());
  }
  std::printf("io: paper.yaml K0 norm %.3f, short_test %.1f s\n", gains.schedule.K0.norm(),
              scenario.duration);
  return 0;
}
