// Outputs published as one set: the files are written into a staging directory beside the
// output directory, and the staging directory then takes the output directory's place in one
// rename (Linux renameat2(RENAME_EXCHANGE) when the directory exists, after which the previous
// set is removed), so a reader, a failure or a signal sees the previous complete set or the new
// one, never a mix. A staging directory is named ".NAME.lpv-out.PID" (NAME = the output
// directory's name, PID = the writer's process id); one whose process is dead (after SIGKILL)
// is removed by the next OutputSet on the same directory.
#pragma once

#include <csignal>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace lpv_tracker {
namespace apps {

/// SIGINT or SIGTERM arrived (see install_interrupt_handlers()).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal)
      : std::runtime_error(signal == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"),
        signal_(signal) {}
  int signal() const noexcept { return signal_; }
  /// The exit code documented in docs/tools.md: 128 + the signal number (130, 143).
  int exit_code() const noexcept { return 128 + signal_; }

 private:
  int signal_;
};

/// SIGINT and SIGTERM only set a flag from now on; throw_if_interrupted() turns it into
/// Interrupted, so that destructors (OutputSet's) clean up on the normal path.
void install_interrupt_handlers();
/// Throws Interrupted if SIGINT or SIGTERM has arrived.
void throw_if_interrupted();

class OutputSet {
 public:
  /// `dir` will hold exactly the files `names` (a symbolic link is followed). Creates dir's
  /// parent if missing, removes stale staging directories of dead processes beside it and
  /// creates this process's one. Throws std::runtime_error naming `dir` if it exists and is not
  /// a directory, or holds anything but `names` (and the "NAME.tmp.PID" files of the earlier
  /// file-by-file scheme): the whole directory is replaced. `also_replaced`: more names an
  /// earlier set in `dir` may hold, which the new set drops (lpv_sim --no-trace).
  OutputSet(const std::string& dir, std::vector<std::string> names,
            std::vector<std::string> also_replaced = {});
  /// Removes the staging directory unless published.
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// Writes one of `names` into the staging directory (flushed to disk by publish()). Throws
  /// std::runtime_error naming the file.
  void write(const std::string& name, const std::string& text);
  /// One of `names` written in pieces into the staging directory through a buffer of about
  /// `capacity` bytes, so that memory does not grow with the file (a long run's trace). Append
  /// to buffer(), call flush_if_full() now and then, and close() at the end (the file then
  /// counts as written; its disk writes start, publish() waits for them). Throws
  /// std::runtime_error naming the file.
  class Stream {
   public:
    ~Stream();
    Stream(Stream&& other) noexcept;
    Stream(const Stream&) = delete;
    Stream& operator=(const Stream&) = delete;
    Stream& operator=(Stream&&) = delete;

    std::string& buffer() noexcept { return buffer_; }
    /// Writes the buffer out once it holds `capacity` bytes or more.
    void flush_if_full() {
      if (buffer_.size() >= capacity_) flush();
    }
    void flush();
    void close();

   private:
    friend class OutputSet;
    Stream(OutputSet& set, std::string name, std::size_t capacity);
    OutputSet* set_;
    std::string name_, path_, buffer_;
    std::size_t capacity_;
    int fd_ = -1;
  };
  Stream open(const std::string& name, std::size_t capacity = std::size_t(1) << 16);

  /// Every name written: each file is flushed to disk (fsync; an error names the file), then
  /// the staging directory replaces `dir`; the previous set is removed.
  void publish();

  const std::string& dir() const noexcept { return dir_; }
  const std::string& staging() const noexcept { return staging_; }

 private:
  void check_contents(const std::string& path) const;
  /// fsync and close of the files closed since (the first fsync's journal commit usually
  /// carries the others' metadata too).
  void sync_written_files();

  struct Unsynced {
    std::string path;
    int fd;
  };

  std::string dir_;
  std::string staging_;
  std::vector<std::string> names_;
  std::vector<std::string> also_replaced_;
  std::vector<std::string> written_;
  std::vector<Unsynced> unsynced_;  ///< written and closed, not yet flushed to disk
  bool published_ = false;
};

/// Removes the staging directories ".NAME.lpv-out.PID" beside `dir` whose PID is not a live
/// process; returns how many. Called by OutputSet's constructor.
int remove_stale_staging(const std::string& dir);

}  // namespace apps
}  // namespace lpv_tracker
