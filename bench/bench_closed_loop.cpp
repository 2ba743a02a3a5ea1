// Real-time factor of the closed loop on paper_ramps at 1 kHz physics / 100 Hz control, and of
// the bare plant (wheels held at constant speed, no IMU, no controller) for comparison.
//   lpv_tracker_bench_sim --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// The counter real_time_factor = simulated seconds per wall-clock second.
#include <benchmark/benchmark.h>

#include <string>

#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"

namespace lt = lpv_tracker;

namespace {

const std::string kConfig = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/";
constexpr double kSimulated = 10.0;  // [s] per iteration

void BM_ClosedLoop(benchmark::State& state) {
  const auto scenario = lt::io::load_scenario_file(kConfig + "scenarios/paper_ramps.yaml");
  lt::sim::ClosedLoopOptions o;
  o.controller = static_cast<lt::sim::ControllerKind>(state.range(0));
  o.gains = lt::io::load_gain_file(kConfig + "gains/paper.yaml").schedule;
  if (o.controller == lt::sim::ControllerKind::linear)
    o.gains = lt::io::load_gain_file(kConfig + "gains/linear.yaml").schedule;
  for (auto _ : state) {
    state.PauseTiming();
    lt::sim::ClosedLoop loop(scenario, o);
    state.ResumeTiming();
    while (loop.time() < kSimulated) benchmark::DoNotOptimize(loop.step());
  }
  state.SetLabel(to_string(o.controller));
  state.counters["real_time_factor"] =
      benchmark::Counter(kSimulated * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoop)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_BarePlant(benchmark::State& state) {
  const auto s = lt::io::load_scenario_file(kConfig + "scenarios/paper_ramps.yaml");
  for (auto _ : state) {
    state.PauseTiming();
    lt::sim::Plant plant(s.robot, s.terrain, s.plant_config(), s.robot_start(), s.seed);
    plant.set_wheel_speed_targets(4.0, 4.0);
    state.ResumeTiming();
    for (int k = 0; k < int(kSimulated / 0.01); ++k) plant.step(0.01);
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(kSimulated * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BarePlant)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
