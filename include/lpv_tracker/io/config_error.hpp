// Error thrown by the YAML loaders of lpv_tracker_io (gain, robot, scenario files).
#pragma once

#include <stdexcept>
#include <string>

namespace lpv_tracker {
namespace io {

/// A configuration file could not be used. what() reads "FILE: KEY.PATH: reason", e.g.
/// "config/gains/x.yaml: K0[1][2]: not a finite number"; file() and key() give the parts.
/// key() is empty when the whole file is at fault (unreadable, not YAML, not a mapping).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& reason)
      : std::runtime_error(file + ": " + (key.empty() ? std::string() : key + ": ") + reason),
        file_(file),
        key_(key),
        reason_(reason) {}

  const std::string& file() const noexcept { return file_; }
  const std::string& key() const noexcept { return key_; }
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string file_;
  std::string key_;
  std::string reason_;
};

}  // namespace io
}  // namespace lpv_tracker
