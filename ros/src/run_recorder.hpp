// RunRecorder: the bag of one run, written by the node that runs it (lpv_tracker_plant ~bag).
//
// Why not `rosbag record`: its subscriber queues hold 100 messages each, a number no option
// changes, and in lockstep the run goes as fast as the nodes allow, so a recorder that falls
// behind loses messages, more of them the faster the machine or the busier it is. Here every
// message is written by the thread that publishes it (the plant's own topics) or that received
// it while the plant waits for the step's answer (the controller's topics, see plant_node.cpp),
// so no queue can overflow, at any speed and any load: the bag holds what the run produced, or
// the run fails with an error that names what is missing.
//
// The bag is written to PATH.partial and renamed to PATH by commit(), after a last message
// /lpv_tracker/recording (lpv_tracker/RecordingSummary) with the count of every topic;
// tools/bag_metrics.py checks the bag against it. Without commit() (an error, SIGINT) the partial
// file is removed: PATH is a complete recording or it is not there.
//
// rosbag::Bag::write makes several system calls per message (an uncompressed step of eight
// messages costs 80 us here, LZ4 chunks 50 us), so the bag is LZ4-compressed (`rosbag
// decompress` undoes it) and a writer thread does the writing: write() copies the message into
// a queue of at most kMaxPending and blocks while it is full (back-pressure: the run slows down,
// nothing is dropped); flush() wakes the writer once per step rather than once per message.
#pragma once

#include <lpv_tracker/RecordingSummary.h>
#include <ros/message_traits.h>
#include <ros/time.h>
#include <rosbag/bag.h>

#include <boost/make_shared.hpp>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace lpv_tracker::ros_layer {

class RunRecorder {
 public:
  /// The topic of the summary message written last by commit().
  static constexpr const char* kSummaryTopic = "/lpv_tracker/recording";
  /// Messages copied and not yet written, at most.
  static constexpr std::size_t kMaxPending = 4096;

  /// Opens PATH.partial for writing; throws std::runtime_error naming the file.
  explicit RunRecorder(std::string path) : path_(std::move(path)), partial_(path_ + ".partial") {
    try {
      bag_.open(partial_, rosbag::bagmode::Write);
      bag_.setCompression(rosbag::compression::LZ4);  // fewer system calls; ~20x smaller
    } catch (const rosbag::BagException& e) {
      throw std::runtime_error(partial_ + ": cannot write the bag: " + e.what());
    }
    writer_ = std::thread([this] { write_queued(); });
  }
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  ~RunRecorder() {
    stop_writer();
    if (committed_) return;
    try {
      bag_.close();
    } catch (...) {  // an incomplete recording is removed either way
    }
    std::remove(partial_.c_str());
  }

  /// Queues msg for writing at time t (ROS time) on topic; latched topics (tf_static, a latched
  /// reference_path) are marked so that `rosbag play` latches them too. Throws
  /// std::runtime_error naming the file when the bag could not be written (a full disk).
  template <class M>
  void write(const std::string& topic, const ros::Time& t, const M& msg, bool latched = false) {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [this] { return pending_.size() < kMaxPending || !error_.empty(); });
    if (!error_.empty()) throw std::runtime_error(error_);
    pending_.emplace_back([this, topic, t, msg, latched] {
      if (latched)
        bag_.write(topic, t, msg, latched_header<M>());
      else
        bag_.write(topic, t, msg);
    });
    ++counts_[topic];
    if (pending_.size() >= kMaxPending / 2 && writer_idle_) work_.notify_one();
  }

  /// Lets the writer thread write what is queued (a wake-up per batch, not per message: call
  /// it once per step, e.g. before waiting for the step's answer). Does not block.
  void flush() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (writer_idle_ && !pending_.empty()) work_.notify_one();
  }

  /// Messages of topic queued so far (all of them are in the bag once commit() returns).
  std::uint64_t count(const std::string& topic) const {
    const auto it = counts_.find(topic);
    return it == counts_.end() ? 0 : it->second;
  }
  const std::map<std::string, std::uint64_t>& counts() const { return counts_; }
  const std::string& path() const { return path_; }
  /// The bag is complete at path().
  bool committed() const { return committed_; }

  /// Writes what is queued and the summary, closes the bag and renames it to PATH. Throws
  /// std::runtime_error.
  void commit(const ros::Time& t, const std::string& mode, std::uint64_t steps) {
    stop_writer();
    if (!error_.empty()) throw std::runtime_error(error_);
    lpv_tracker::RecordingSummary s;
    s.header.stamp = t;
    s.mode = mode;
    s.steps = steps;
    for (const auto& [topic, n] : counts_) {
      s.topics.push_back(topic);
      s.counts.push_back(n);
    }
    try {
      bag_.write(kSummaryTopic, t, s);
      bag_.close();
    } catch (const rosbag::BagException& e) {
      throw std::runtime_error(partial_ + ": closing the bag: " + e.what());
    }
    if (std::rename(partial_.c_str(), path_.c_str()) != 0)
      throw std::runtime_error(partial_ + " -> " + path_ + ": " + std::strerror(errno));
    committed_ = true;
  }

 private:
  /// The writer thread: takes all queued writes at once and runs them in order, until stopped
  /// and the queue is empty; the first failure is kept in error_ (and the rest dropped: the bag
  /// is lost anyway).
  void write_queued() {
    std::deque<std::function<void()>> batch;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      writer_idle_ = true;
      work_.wait(lock, [this] { return !pending_.empty() || stopping_; });
      writer_idle_ = false;
      if (pending_.empty()) return;
      batch.swap(pending_);
      space_.notify_all();
      const bool failed = !error_.empty();
      lock.unlock();
      std::string failure;
      try {
        if (!failed)
          for (const auto& job : batch) job();
      } catch (const std::exception& e) {  // rosbag::BagException, std::bad_alloc
        failure = partial_ + ": writing: " + e.what();
      }
      batch.clear();
      lock.lock();
      if (!failure.empty() && error_.empty()) {
        error_ = failure;
        space_.notify_all();
      }
    }
  }

  void stop_writer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    work_.notify_one();
    if (writer_.joinable()) writer_.join();
  }

  template <class M>
  static boost::shared_ptr<ros::M_string> latched_header() {
    auto h = boost::make_shared<ros::M_string>();
    (*h)["type"] = ros::message_traits::datatype<M>();
    (*h)["md5sum"] = ros::message_traits::md5sum<M>();
    (*h)["message_definition"] = ros::message_traits::definition<M>();
    (*h)["latching"] = "1";
    return h;
  }

  std::string path_, partial_;
  rosbag::Bag bag_;
  std::map<std::string, std::uint64_t> counts_;  ///< messages queued per topic
  bool committed_ = false;

  std::mutex mutex_;  ///< guards pending_, stopping_, writer_idle_, error_
  std::condition_variable work_, space_;
  std::deque<std::function<void()>> pending_;
  bool stopping_ = false;
  bool writer_idle_ = false;  ///< the writer waits for work (and needs a notify)
  std::string error_;   ///< the first write failure
  std::thread writer_;  ///< last: started once everything above exists
};

}  // namespace lpv_tracker::ros_layer
