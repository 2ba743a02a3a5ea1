// trace.csv and imu.csv of a closed-loop run (docs/outputs.md), streamed into an output set's
// staging directory through bounded buffers while the loop runs: memory does not grow with the
// run's duration, and the files are still published as one set with metrics.json.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "lpv_tracker/sim/closed_loop.hpp"
#include "output_set.hpp"

namespace lpv_tracker {
namespace apps {

class TraceWriter {
 public:
  /// Opens trace.csv and imu.csv in `set` and writes their header lines; each file's buffer is
  /// written out when it holds `capacity` bytes [B].
  explicit TraceWriter(OutputSet& set, std::size_t capacity = std::size_t(1) << 16)
      : trace_(set.open("trace.csv", capacity)), imu_(set.open("imu.csv", capacity)) {
    const std::vector<std::string>& cols = sim::trace_columns();
    for (std::size_t i = 0; i < cols.size(); ++i)
      trace_.buffer() += cols[i] + (i + 1 < cols.size() ? "," : "\n");
    imu_.buffer() += sim::imu_csv_header();
  }

  /// One control period: its trace row and the IMU samples consumed in it.
  void add(const sim::TraceRow& row, const std::vector<sim::StampedImuSample>& imu) {
    sim::append_csv(row, trace_.buffer());
    trace_.flush_if_full();
    for (const sim::StampedImuSample& s : imu) sim::append_imu_csv(s, imu_.buffer());
    imu_.flush_if_full();
  }

  /// Writes the rest and flushes both files to disk (they then count as written in the set).
  void close() {
    trace_.close();
    imu_.close();
  }

 private:
  OutputSet::Stream trace_, imu_;
};

}  // namespace apps
}  // namespace lpv_tracker
