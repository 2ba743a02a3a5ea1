#include "config_dir.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace lpv_tracker {
namespace sim {
namespace detail {

namespace {

namespace fs = std::filesystem;

const char kMarker = 0;  // an address inside this library (or the executable it is linked into)

/// The shared library holding this code, else the running executable; empty if unknown.
fs::path own_file() {
  Dl_info info{};
  if (dladdr(&kMarker, &info) != 0 && info.dli_fname != nullptr) {
    const std::string name = fs::path(info.dli_fname).filename().string();
    const std::size_t so = name.rfind(".so");  // libX.so or libX.so.1.2
    if (so != std::string::npos && (so + 3 == name.size() || name[so + 3] == '.'))
      return fs::path(info.dli_fname);
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

bool has_gains(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "gains", ec);
}

}  // namespace

std::string config_dir() {
  const char* env = std::getenv("LPV_TRACKER_CONFIG_DIR");
  if (env != nullptr && *env != '\0') return env;
  const fs::path file = own_file();
  if (!file.empty()) {
    for (const char* relative : {LPV_TRACKER_CONFIG_FROM_LIBDIR, LPV_TRACKER_CONFIG_FROM_BINDIR,
                                 LPV_TRACKER_CONFIG_FROM_NODEDIR}) {
      const fs::path dir = (file.parent_path() / relative).lexically_normal();
      if (has_gains(dir)) return dir.string();
    }
  }
  if (has_gains(LPV_TRACKER_SOURCE_CONFIG_DIR)) return LPV_TRACKER_SOURCE_CONFIG_DIR;
  return LPV_TRACKER_INSTALLED_CONFIG_DIR;
}

}  // namespace detail
}  // namespace sim
}  // namespace lpv_tracker
