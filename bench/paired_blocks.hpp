// A step and its floor timed side by side: alternating blocks of steps on the same stream, so
// that what moves two separate benchmarks by 10-30 % on a shared machine (the clock's speed, a
// neighbour's load, another benchmark's cache footprint) is the same for both halves of a pair
// and cancels in their ratio.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

namespace lpv_tracker_bench {

/// Runs `ours()` and `floor()` (each one step, true when it was ok) in blocks of kBlock steps,
/// ours first in even iterations and the floor first in odd ones, each block timed on its own
/// (steady_clock). Sets the counters ratio (the median over the block pairs of ours' block time
/// over the floor's), ours_ns and floor_ns (the median block time per step [ns]) and pairs.
/// Returns the number of steps that were not ok.
template <int kBlock, typename Ours, typename Floor>
std::int64_t run_paired_blocks(benchmark::State& state, Ours& ours, Floor& floor) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> ratio, ours_ns, floor_ns;
  std::int64_t not_ok = 0;
  bool ours_first = true;
  const auto block = [&not_ok](auto& step) {
    const Clock::time_point t0 = Clock::now();
    for (int i = 0; i < kBlock; ++i) not_ok += step() ? 0 : 1;
    return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kBlock;
  };
  for (auto _ : state) {
    double a, b;
    if (ours_first) {
      a = block(ours);
      b = block(floor);
    } else {
      b = block(floor);
      a = block(ours);
    }
    ours_first = !ours_first;
    ratio.push_back(a / b);
    ours_ns.push_back(a);
    floor_ns.push_back(b);
  }
  const auto median = [](std::vector<double>& v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  state.counters["pairs"] = double(ratio.size());
  state.counters["ratio"] = median(ratio);
  state.counters["ours_ns"] = median(ours_ns);
  state.counters["floor_ns"] = median(floor_ns);
  return not_ok;
}

}  // namespace lpv_tracker_bench
