#include "trace_writer.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <string>

namespace lpv_tracker {
namespace apps {

TraceWriter::TraceWriter(OutputSet& set, std::size_t capacity)
    : trace_(set.open("trace.csv", capacity)),
      imu_(set.open("imu.csv", capacity)),
      batches_(std::make_unique<Batch[]>(kBatches)) {
  const std::vector<std::string>& cols = sim::trace_columns();
  for (std::size_t i = 0; i < cols.size(); ++i)
    trace_.buffer() += cols[i] + (i + 1 < cols.size() ? "," : "\n");
  imu_.buffer() += sim::imu_csv_header();
  writer_ = std::thread([this] { write_batches(); });
}

TraceWriter::~TraceWriter() {
  if (writer_.joinable()) stop(/*drop=*/true);
}

void TraceWriter::add(const sim::TraceRow& row, const std::vector<sim::StampedImuSample>& imu) {
  if (batches_[filling_].n_rows == kBatchRows) hand_over();
  Batch* b = &batches_[filling_];
  b->rows[b->n_rows++] = row;
  for (const sim::StampedImuSample& s : imu) {
    if (b->n_imu == kBatchImuSamples) {
      hand_over();
      b = &batches_[filling_];
    }
    b->imu[b->n_imu++] = s;
  }
}

void TraceWriter::close() {
  const Batch& b = batches_[filling_];
  if (b.n_rows > 0 || b.n_imu > 0) hand_over();
  stop(/*drop=*/false);
  if (error_) std::rethrow_exception(error_);
  trace_.close();
  imu_.close();
}

void TraceWriter::hand_over() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (error_) std::rethrow_exception(error_);
  ++queued_;  // no wake-up: the writer looks every kWriterPeriod (a wake-up per batch costs
              // the loop's thread its core on a loaded machine)
  // The next batch of the ring is free once fewer than all of them are queued.
  loop_waiting_ = true;
  changed_.wait(lock, [this] { return queued_ < kBatches || error_; });
  loop_waiting_ = false;
  if (error_) std::rethrow_exception(error_);
  lock.unlock();
  filling_ = (filling_ + 1) % kBatches;
  batches_[filling_].n_rows = 0;
  batches_[filling_].n_imu = 0;
}

void TraceWriter::stop(bool drop) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    drop_ = drop;
  }
  changed_.notify_all();
  writer_.join();
}

void TraceWriter::write_batches() {
  // Throughput work beside the loop: a batch policy thread does not preempt the loop's thread
  // when it wakes up (a hint; the normal policy otherwise).
  const sched_param param{};
  (void)pthread_setschedparam(pthread_self(), SCHED_BATCH, &param);
  (void)pthread_setname_np(pthread_self(), "lpv_sim-trace");  // in top, perf (--comm)
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    while (queued_ == 0 && !stopping_) changed_.wait_for(lock, kWriterPeriod);
    if (queued_ == 0 || drop_) return;  // stopped: nothing (more) to write
    if (!error_) {
      lock.unlock();
      try {
        write(batches_[writing_]);
      } catch (...) {
        lock.lock();
        error_ = std::current_exception();
        lock.unlock();
      }
      lock.lock();
    }
    writing_ = (writing_ + 1) % kBatches;
    --queued_;
    if (loop_waiting_) changed_.notify_all();
  }
}

void TraceWriter::write(const Batch& b) {
  for (std::size_t i = 0; i < b.n_rows; ++i) {
    sim::append_csv(b.rows[i], trace_.buffer());
    trace_.flush_if_full();
  }
  for (std::size_t i = 0; i < b.n_imu; ++i) {
    sim::append_imu_csv(b.imu[i], imu_.buffer());
    imu_.flush_if_full();
  }
}

}  // namespace apps
}  // namespace lpv_tracker
