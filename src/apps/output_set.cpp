#include "output_set.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>  // renameat2 (glibc >= 2.28)
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace lpv_tracker {
namespace apps {
namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int s) {
  g_signal = s;
}

const char* kStagingTag = ".lpv-out.";
const char* kOldTag = ".lpv-old.";  // the previous set, where RENAME_EXCHANGE is not supported

/// PID of a staging (or previous-set) directory name ".NAME.lpv-out.PID" of `name`, or -1.
long staging_pid(const std::string& entry, const std::string& name) {
  for (const char* tag : {kStagingTag, kOldTag}) {
    const std::string prefix = "." + name + tag;
    if (entry.size() <= prefix.size() || entry.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = entry.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
      return -1;
    return std::stol(digits);
  }
  return -1;
}

bool process_alive(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

/// "NAME.tmp.PID" of one of `names`: the file-by-file writer's temporary (an old litter).
bool old_temporary(const std::string& entry, const std::vector<std::string>& names) {
  for (const std::string& n : names) {
    const std::string prefix = n + ".tmp.";
    if (entry.size() > prefix.size() && entry.compare(0, prefix.size(), prefix) == 0 &&
        entry.find_first_not_of("0123456789", prefix.size()) == std::string::npos)
      return true;
  }
  return false;
}

[[noreturn]] void fail(const std::string& path, const std::string& what, int err) {
  throw std::runtime_error(path + ": " + what + ": " + std::strerror(err));
}

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open to flush", errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) fail(path, "cannot flush", err);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

void throw_if_interrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

int remove_stale_staging(const std::string& dir) {
  const fs::path d(dir);
  const fs::path parent = d.parent_path().empty() ? fs::path(".") : d.parent_path();
  const std::string name = d.filename().string();
  int removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const long pid = staging_pid(e.path().filename().string(), name);
    if (pid < 0 || process_alive(pid)) continue;
    std::error_code rm;
    fs::remove_all(e.path(), rm);
    if (!rm) ++removed;
  }
  return removed;
}

OutputSet::OutputSet(const std::string& dir, std::vector<std::string> names,
                     std::vector<std::string> also_replaced)
    : names_(std::move(names)), also_replaced_(std::move(also_replaced)) {
  fs::path d = fs::path(dir).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();  // "out/" -> "out"
  std::error_code ec;
  if (fs::is_symlink(d, ec)) d = fs::canonical(d);
  if (d.filename().empty() || d.filename() == "." || d.filename() == "..") d = fs::absolute(d);
  d = d.lexically_normal();
  if (d.filename().empty()) d = d.parent_path();
  dir_ = d.string();
  if (fs::exists(d, ec)) {
    if (!fs::is_directory(d, ec)) throw std::runtime_error(dir_ + ": exists and is not a directory");
    check_contents(dir_);
  }
  const fs::path parent = d.parent_path().empty() ? fs::path(".") : d.parent_path();
  fs::create_directories(parent);
  remove_stale_staging(dir_);
  staging_ = (parent / ("." + d.filename().string() + kStagingTag + std::to_string(::getpid())))
                 .string();
  fs::remove_all(staging_);  // our own PID's leftover (a reused PID)
  if (::mkdir(staging_.c_str(), 0777) != 0) fail(staging_, "cannot create", errno);
}

OutputSet::~OutputSet() {
  for (const Unsynced& f : unsynced_) ::close(f.fd);
  if (published_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void OutputSet::check_contents(const std::string& path) const {
  for (const auto& e : fs::directory_iterator(path)) {
    const std::string entry = e.path().filename().string();
    if (std::find(names_.begin(), names_.end(), entry) != names_.end()) continue;
    if (std::find(also_replaced_.begin(), also_replaced_.end(), entry) != also_replaced_.end())
      continue;
    if (old_temporary(entry, names_)) continue;
    std::string list;
    for (const std::string& n : names_) list += (list.empty() ? "" : ", ") + n;
    throw std::runtime_error(dir_ + ": holds '" + entry + "', which is not an output (" + list +
                             "); the whole directory is replaced by the new outputs, so give a "
                             "new or empty directory, or one of earlier outputs");
  }
}

void OutputSet::write(const std::string& name, const std::string& text) {
  Stream s = open(name, 0);
  s.buffer() = text;
  s.close();
}

OutputSet::Stream OutputSet::open(const std::string& name, std::size_t capacity) {
  if (std::find(names_.begin(), names_.end(), name) == names_.end())
    throw std::logic_error("OutputSet::open: " + name + " is not one of the outputs");
  return Stream(*this, name, capacity);
}

OutputSet::Stream::Stream(OutputSet& set, std::string name, std::size_t capacity)
    : set_(&set),
      name_(std::move(name)),
      path_((fs::path(set.staging_) / name_).string()),
      capacity_(capacity) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) fail(path_, "cannot create", errno);
  buffer_.reserve(capacity_ + 4096);
}

OutputSet::Stream::Stream(Stream&& o) noexcept
    : set_(o.set_),
      name_(std::move(o.name_)),
      path_(std::move(o.path_)),
      buffer_(std::move(o.buffer_)),
      capacity_(o.capacity_),
      fd_(o.fd_) {
  o.fd_ = -1;
}

OutputSet::Stream::~Stream() {
  if (fd_ >= 0) ::close(fd_);  // not closed: the file is not written (the set is not published)
}

void OutputSet::Stream::flush() {
  if (fd_ < 0) throw std::logic_error("OutputSet::Stream: " + path_ + " is closed");
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(path_, "cannot write", n < 0 ? errno : ENOSPC);
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void OutputSet::Stream::close() {
  flush();
  // The disk writes start now; publish() waits for them (fsync). One journal commit then
  // covers every file of the set instead of one commit per file's fsync.
  (void)::sync_file_range(fd_, 0, 0, SYNC_FILE_RANGE_WRITE);  // a hint: fsync reports errors
  set_->unsynced_.push_back({path_, fd_});
  fd_ = -1;
  set_->written_.push_back(name_);
}

void OutputSet::sync_written_files() {
  while (!unsynced_.empty()) {  // in the order written; the rest are closed by ~OutputSet
    const Unsynced f = unsynced_.front();
    unsynced_.erase(unsynced_.begin());
    if (::fsync(f.fd) != 0) {
      const int err = errno;
      ::close(f.fd);
      fail(f.path, "cannot flush", err);
    }
    if (::close(f.fd) != 0) fail(f.path, "cannot write", errno);
  }
}

void OutputSet::publish() {
  for (const std::string& n : names_)
    if (std::find(written_.begin(), written_.end(), n) == written_.end())
      throw std::logic_error("OutputSet::publish: " + n + " was not written");
  sync_written_files();
  fsync_path(staging_, O_RDONLY | O_DIRECTORY);
  const std::string parent = fs::path(staging_).parent_path().string();
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    check_contents(dir_);  // nothing foreign arrived while the outputs were made
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) == 0) {
      published_ = true;
      fs::remove_all(staging_, ec);  // now the previous set
    } else if (errno == EINVAL || errno == ENOSYS) {  // a file system without exchange
      const fs::path d(dir_);
      const std::string old = (fs::path(parent) / ("." + d.filename().string() + kOldTag +
                                                    std::to_string(::getpid())))
                                  .string();
      fs::remove_all(old, ec);
      if (::rename(dir_.c_str(), old.c_str()) != 0)
        fail(dir_, "cannot move the previous outputs aside", errno);
      if (::rename(staging_.c_str(), dir_.c_str()) != 0)
        fail(dir_, "cannot rename " + staging_ + " into place", errno);
      published_ = true;
      fs::remove_all(old, ec);
    } else {
      fail(dir_, "cannot exchange with " + staging_, errno);
    }
  } else {
    if (::rename(staging_.c_str(), dir_.c_str()) != 0)
      fail(dir_, "cannot rename " + staging_ + " into place", errno);
    published_ = true;
  }
  fsync_path(parent, O_RDONLY | O_DIRECTORY);
}

}  // namespace apps
}  // namespace lpv_tracker
