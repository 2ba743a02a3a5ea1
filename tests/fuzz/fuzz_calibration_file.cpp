// libFuzzer harness of the calibration-file loader (load_calibration_file) and its writer
// (format_calibration_yaml). Accepted outcomes: a CalibrationFile whose Kalman config validates
// and which survives a write + read round trip, or a ConfigError naming the file.
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "lpv_tracker/io/calibration_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = lpv_tracker::io;
  const std::string path = (lpv_fuzz::scratch_dir() / "calibration.yaml").string();
  lpv_fuzz::write_file(path, data, size);
  io::CalibrationFile c;
  try {
    c = io::load_calibration_file(path);
  } catch (const io::ConfigError& e) {
    LPV_FUZZ_CHECK(e.file() == path);
    LPV_FUZZ_CHECK(!e.reason().empty());
    return 0;
  }
  c.apply_to(lpv_tracker::KalmanPitchConfig<double>{}).validate();
  // What the writer produces from an accepted file must load again (no ConfigError here).
  const std::string text = io::format_calibration_yaml(c);
  const std::string again = (lpv_fuzz::scratch_dir() / "roundtrip.yaml").string();
  lpv_fuzz::write_file(again, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  const io::CalibrationFile back = io::load_calibration_file(again);
  LPV_FUZZ_CHECK(back.standard_errors.has_value() == c.standard_errors.has_value());
  LPV_FUZZ_CHECK(back.fit.has_value() == c.fit.has_value());
  LPV_FUZZ_CHECK(back.recording == c.recording && back.tool == c.tool);
  return 0;
}
