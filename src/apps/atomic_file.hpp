// Atomic file output: the text goes to a temporary file in the target's directory, is flushed,
// then renamed over the target, so a reader never sees a half-written file.
#pragma once

#include <string>

namespace lpv_tracker {
namespace apps {

/// Writes `text` to `path` atomically. Throws std::runtime_error naming the file on failure.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace apps
}  // namespace lpv_tracker
