// libFuzzer harness of the gain-file loader (parse_gain_file, the text entry point of
// load_gain_file). Accepted outcomes: a GainFile, or a ConfigError (GainVerificationError is one)
// naming the file. An accepted gain must satisfy what the loader promises.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "lpv_tracker/io/gain_file.hpp"

namespace {

void run(const std::string& text, bool allow_unverified) {
  lpv_tracker::io::GainLoadOptions opt;
  opt.allow_unverified = allow_unverified;
  try {
    const lpv_tracker::io::GainFile g = lpv_tracker::io::parse_gain_file(text, "fuzz.yaml", opt);
    g.schedule.validate();  // finite, p_min <= p_max (throws std::invalid_argument otherwise)
    LPV_FUZZ_CHECK(g.grid.n_p >= 1 && g.grid.n_omega >= 1);
    LPV_FUZZ_CHECK(std::isfinite(g.omega_r_min) && g.omega_r_min <= g.omega_r_max);
    if (!allow_unverified) LPV_FUZZ_CHECK(g.verified());
  } catch (const lpv_tracker::io::ConfigError& e) {
    LPV_FUZZ_CHECK(e.file() == "fuzz.yaml");
    LPV_FUZZ_CHECK(!e.reason().empty());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  run(text, false);
  run(text, true);
  return 0;
}
