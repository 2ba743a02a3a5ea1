// Shared helpers of the libFuzzer harnesses: the loaders under test read files, so each input
// is written to a scratch file first. Every harness accepts ConfigError (the loaders' documented
// failure) and lets anything else escape, which libFuzzer reports as a crash; so are ASan/UBSan
// reports and broken post-conditions (std::abort via LPV_FUZZ_CHECK).
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#define LPV_FUZZ_CHECK(cond)                                                        \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)

namespace lpv_fuzz {

/// A fresh scratch directory under $TMPDIR (or /tmp), one per process.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string templ = std::string(base && *base ? base : "/tmp") + "/lpv_fuzz_XXXXXX";
    if (!mkdtemp(templ.data())) {
      std::perror("mkdtemp");
      std::abort();
    }
    return std::filesystem::path(templ);
  }();
  return dir;
}

/// Writes the fuzzer's bytes to `path` (creating its directory).
inline void write_file(const std::filesystem::path& path, const std::uint8_t* data,
                       std::size_t size) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::perror("write_file");
    std::abort();
  }
}

}  // namespace lpv_fuzz
