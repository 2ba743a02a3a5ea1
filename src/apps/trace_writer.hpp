// trace.csv and imu.csv of a closed-loop run (docs/outputs.md), streamed into an output set's
// staging directory through bounded buffers while the loop runs: memory does not grow with the
// run's duration, and the files are still published as one set with metrics.json.
//
// The rows are formatted ("%.9g" through sim::write_g9) and written by a writer thread, so that
// the loop's thread only copies each fixed-size row into a ring of preallocated batches. A full
// batch is queued under a mutex without waking the writer, which looks for queued batches every
// kWriterPeriod (a wake-up per batch would cost the loop's thread its core on a loaded machine);
// the loop blocks only when every batch of the ring is still queued, until the writer frees
// one. No row is ever dropped, the bytes do not depend on the timing, and the memory stays the
// ring's.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "lpv_tracker/sim/closed_loop.hpp"
#include "output_set.hpp"

namespace lpv_tracker {
namespace apps {

class TraceWriter {
 public:
  /// Rows and IMU samples a batch holds, and the batches in the ring (0.53 MiB; at
  /// paper_ramps' 64 us a control period, 60 ms of rows ahead of the writer).
  static constexpr std::size_t kBatchRows = 64;
  static constexpr std::size_t kBatchImuSamples = 128;
  static constexpr std::size_t kBatches = 16;
  /// How often the writer looks for queued batches (close() wakes it at once).
  static constexpr std::chrono::milliseconds kWriterPeriod{5};

  /// Opens trace.csv and imu.csv in `set`, writes their header lines and starts the writer
  /// thread; each file's buffer is written out when it holds `capacity` bytes [B].
  explicit TraceWriter(OutputSet& set, std::size_t capacity = std::size_t(1) << 16);
  /// Stops the writer thread; what it has not written is dropped (the set is not published).
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  /// One control period: its trace row and the IMU samples consumed in it. Copies them (no
  /// allocation); blocks only when every batch of the ring is queued for the writer.
  /// Rethrows the writer's error (a file that cannot be written), naming the file.
  void add(const sim::TraceRow& row, const std::vector<sim::StampedImuSample>& imu);

  /// Hands the last rows over, waits for the writer, then writes the rest and flushes both files
  /// to disk (they then count as written in the set). Rethrows the writer's error.
  void close();

 private:
  struct Batch {
    std::array<sim::TraceRow, kBatchRows> rows;
    std::array<sim::StampedImuSample, kBatchImuSamples> imu;
    std::size_t n_rows = 0, n_imu = 0;
  };

  /// Queues the filled batch for the writer (no wake-up); the next one in the ring is filled
  /// once the writer is done with it.
  void hand_over();
  /// Tells the writer there is nothing more (`drop`: not even the batches queued) and joins.
  void stop(bool drop);
  /// The writer thread: formats and writes each batch queued, in order, until stopped.
  void write_batches();
  void write(const Batch& b);

  OutputSet::Stream trace_, imu_;
  std::unique_ptr<Batch[]> batches_;  ///< the ring, on the heap
  std::size_t filling_ = 0;           ///< the batch the loop's thread fills
  std::size_t writing_ = 0;           ///< the oldest batch queued (the writer's only)

  std::mutex mutex_;
  std::condition_variable changed_;
  std::size_t queued_ = 0;  ///< batches handed over and not yet written
  bool stopping_ = false;
  bool loop_waiting_ = false;  ///< the loop's thread waits for a free batch
  bool drop_ = false;
  std::exception_ptr error_;  ///< the writer's failure; it then writes nothing more
  std::thread writer_;
};

}  // namespace apps
}  // namespace lpv_tracker
