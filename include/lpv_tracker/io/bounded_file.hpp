// Reading an input file with bounded work: only a regular file (never a FIFO, a device such as
// /dev/zero, or a directory, which would block or never end), and at most a documented size.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace lpv_tracker {
namespace io {

/// Largest gain, robot, scenario or calibration file the loaders read [bytes] (1 MiB; the
/// shipped ones are under 10 KiB).
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t(1) << 20;
/// Largest heightfield grid file (CSV or PGM) a scenario names [bytes] (8 MiB; the shipped one
/// is under 40 KiB).
inline constexpr std::size_t kMaxTerrainFileBytes = std::size_t(8) << 20;
/// Largest imu.csv recording lpv_calibrate reads [bytes] (256 MiB: about 9 hours at 100 Hz).
inline constexpr std::size_t kMaxRecordingFileBytes = std::size_t(256) << 20;

/// The file could not be read; what() is the reason alone ("is a FIFO, not a regular file",
/// "is 2000000 bytes, more than the 1048576-byte limit", "cannot open the file: ..."), for the
/// caller to prefix with the file name.
class FileRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole content of `path`, a regular file of at most max_bytes. Opens without blocking
/// (O_NONBLOCK, then checks the descriptor's type), so a FIFO is refused, not waited on.
/// Throws FileRefused.
std::string read_bounded_file(const std::string& path, std::size_t max_bytes);

}  // namespace io
}  // namespace lpv_tracker
