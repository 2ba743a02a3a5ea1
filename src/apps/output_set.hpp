// Outputs published as one set: the files are written into a staging directory beside the
// output directory, and the staging directory then takes the output directory's place in one
// rename (Linux renameat2(RENAME_EXCHANGE) when the directory exists, after which the previous
// set is removed), so a reader, a failure or a signal sees the previous complete set or the new
// one, never a mix. A staging directory is named ".NAME.lpv-out.PID" (NAME = the output
// directory's name, PID = the writer's process id); one whose process is dead (after SIGKILL)
// is removed by the next OutputSet on the same directory.
#pragma once

#include <csignal>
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
  /// file-by-file scheme): the whole directory is replaced.
  OutputSet(const std::string& dir, std::vector<std::string> names);
  /// Removes the staging directory unless published.
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// Writes one of `names` into the staging directory (flushed to disk). Throws
  /// std::runtime_error naming the file.
  void write(const std::string& name, const std::string& text);
  /// Every name written: the staging directory replaces `dir`; the previous set is removed.
  void publish();

  const std::string& dir() const noexcept { return dir_; }
  const std::string& staging() const noexcept { return staging_; }

 private:
  void check_contents(const std::string& path) const;

  std::string dir_;
  std::string staging_;
  std::vector<std::string> names_;
  std::vector<std::string> written_;
  bool published_ = false;
};

/// Removes the staging directories ".NAME.lpv-out.PID" beside `dir` whose PID is not a live
/// process; returns how many. Called by OutputSet's constructor.
int remove_stale_staging(const std::string& dir);

}  // namespace apps
}  // namespace lpv_tracker
