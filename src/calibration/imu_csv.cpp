// imu.csv reader of lpv_tracker_calibration (pitch_calibration.hpp).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "lpv_tracker/calibration/pitch_calibration.hpp"
#include "lpv_tracker/io/bounded_file.hpp"

namespace lpv_tracker {
namespace calibration {
namespace {

std::string where(const std::string& file, std::size_t line, std::size_t sample) {
  std::string s = file + ": ";
  if (line > 0) s += "line " + std::to_string(line);
  if (sample > 0) s += " (sample " + std::to_string(sample) + ")";
  return line > 0 || sample > 0 ? s + ": " : s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

const char* const kColumns[7] = {"t", "ax", "ay", "az", "gx", "gy", "gz"};

}  // namespace

RecordingError::RecordingError(const std::string& file, std::size_t line, std::size_t sample,
                               const std::string& reason)
    : std::runtime_error(where(file, line, sample) + reason),
      file_(file),
      line_(line),
      sample_(sample),
      reason_(reason) {}

namespace {

// has_lines: the recording came from an imu.csv (header on line 1, sample i on line i + 1).
void check(ImuRecording& rec, const ImuCsvOptions& options, bool has_lines) {
  options.validate();
  const std::size_t n = rec.samples.size();
  if (rec.time.size() != n)
    throw RecordingError(rec.file, 0, 0, "time stamps and samples differ in number");
  auto line_of = [has_lines](std::size_t i) { return has_lines ? i + 2 : std::size_t(0); };
  if (n == 0) throw RecordingError(rec.file, 0, 0, "no samples (empty recording)");
  for (std::size_t i = 0; i < n; ++i) {
    const ImuSample<double>& s = rec.samples[i];
    const double v[7] = {rec.time[i],          s.specific_force.x(), s.specific_force.y(),
                         s.specific_force.z(), s.angular_rate.x(),   s.angular_rate.y(),
                         s.angular_rate.z()};
    for (int c = 0; c < 7; ++c)
      if (!std::isfinite(v[c]))
        throw RecordingError(rec.file, line_of(i), i + 1,
                             std::string(kColumns[c]) + " is " + fmt(v[c]) +
                                 " (NaN or infinite samples cannot be calibrated on)");
  }
  if (n < options.min_samples)
    throw RecordingError(rec.file, 0, 0,
                         "too short: " + std::to_string(n) + " samples, at least " +
                             std::to_string(options.min_samples) + " are needed");
  std::vector<double> steps(n - 1);
  for (std::size_t i = 1; i < n; ++i) {
    steps[i - 1] = rec.time[i] - rec.time[i - 1];
    if (!(steps[i - 1] > 0.0))
      throw RecordingError(rec.file, line_of(i), i + 1,
                           "time stamp t = " + fmt(rec.time[i]) + " s is not after the previous " +
                               fmt(rec.time[i - 1]) + " s (time stamps must increase)");
  }
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (std::fabs(steps[i] - median) > options.max_period_deviation * median)
      throw RecordingError(
          rec.file, line_of(i + 1), i + 2,
          "irregular sampling: step " + fmt(steps[i]) + " s from t = " + fmt(rec.time[i]) +
              " s, the median period is " + fmt(median) + " s (more than " +
              fmt(100.0 * options.max_period_deviation) + "% off: a gap, a duplicate or jitter)");
  rec.period = (rec.time.back() - rec.time.front()) / double(n - 1);
}

}  // namespace

void check_recording(ImuRecording& rec, const ImuCsvOptions& options) {
  check(rec, options, false);
}

ImuRecording read_imu_csv(const std::string& path, const ImuCsvOptions& options) {
  options.validate();
  std::istringstream in;  // the whole file: a regular file of at most kMaxRecordingFileBytes
  try {
    in.str(io::read_bounded_file(path, io::kMaxRecordingFileBytes));
  } catch (const io::FileRefused& e) {
    throw RecordingError(path, 0, 0, e.what());
  }
  ImuRecording rec;
  rec.file = path;
  std::string line;
  std::size_t lineno = 0;
  bool header = false;
  std::size_t blank_at = 0;  // a blank line seen (only allowed at the end)
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty()) {
      if (blank_at == 0) blank_at = lineno;
      continue;
    }
    if (blank_at != 0) throw RecordingError(path, blank_at, 0, "blank line inside the data");
    if (!header) {
      std::string want;
      for (int c = 0; c < 7; ++c) want += std::string(c ? "," : "") + kColumns[c];
      std::string got;
      for (char ch : t)
        if (ch != ' ' && ch != '\t') got += ch;
      if (got != want)
        throw RecordingError(
            path, lineno, 0,
            "expected the header '" + want + "' (docs/outputs.md), got '" + t + "'");
      header = true;
      continue;
    }
    const std::size_t sample = rec.samples.size() + 1;
    double v[7];
    std::stringstream ss(t);
    std::string field;
    int c = 0;
    while (std::getline(ss, field, ',')) {
      if (c >= 7) throw RecordingError(path, lineno, sample, "more than 7 columns");
      const std::string f = trim(field);
      char* end = nullptr;
      errno = 0;
      v[c] = std::strtod(f.c_str(), &end);
      if (f.empty() || end != f.c_str() + f.size())
        throw RecordingError(path, lineno, sample,
                             std::string(kColumns[c]) + ": not a number: '" + f + "'");
      if (!std::isfinite(v[c]))
        throw RecordingError(path, lineno, sample,
                             std::string(kColumns[c]) + " is " + f +
                                 " (NaN or infinite samples cannot be calibrated on)");
      ++c;
    }
    if (c != 7)
      throw RecordingError(path, lineno, sample,
                           "expected 7 columns (t,ax,ay,az,gx,gy,gz), got " + std::to_string(c));
    ImuSample<double> s;
    s.specific_force = {v[1], v[2], v[3]};
    s.angular_rate = {v[4], v[5], v[6]};
    rec.time.push_back(v[0]);
    rec.samples.push_back(s);
  }
  if (!header) throw RecordingError(path, 0, 0, "empty file (no header, no samples)");
  if (rec.samples.empty()) throw RecordingError(path, 0, 0, "no samples after the header");
  check(rec, options, true);
  return rec;
}

}  // namespace calibration
}  // namespace lpv_tracker
