#include "lpv_tracker/io/bounded_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>

namespace lpv_tracker {
namespace io {
namespace {

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

/// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_bounded_file(const std::string& path, std::size_t max_bytes) {
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) throw FileRefused(std::string("cannot open the file: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0)
    throw FileRefused(std::string("cannot read the file: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    throw FileRefused(std::string("is ") + kind_of(st.st_mode) + ", not a regular file");
  const auto limit = [max_bytes](std::size_t size) {
    return FileRefused("is " + std::to_string(size) + " bytes, more than the " +
                       std::to_string(max_bytes) + "-byte limit");
  };
  if (std::size_t(st.st_size) > max_bytes) throw limit(std::size_t(st.st_size));
  std::string text(std::size_t(st.st_size), '\0');
  std::size_t got = 0;
  for (;;) {  // until end of file; a file that grows while being read stops at the limit
    if (got == text.size()) {
      if (text.size() > max_bytes) throw limit(text.size());
      text.resize(std::min(max_bytes + 1, std::max<std::size_t>(4096, 2 * text.size())));
    }
    const ssize_t n = ::read(f.fd, &text[got], text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw FileRefused(std::string("cannot read the file: ") + std::strerror(errno));
    if (n == 0) break;
    got += std::size_t(n);
  }
  if (got > max_bytes) throw limit(got);
  text.resize(got);
  return text;
}

}  // namespace io
}  // namespace lpv_tracker
