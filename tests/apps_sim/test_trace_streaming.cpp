// lpv_sim's trace.csv and imu.csv stream to disk through bounded buffers (trace_writer.hpp);
// they must equal, byte for byte, the text the in-memory writer made before (every row held to
// the end, each number printed with snprintf "%.9g"), and the numbers must be printf's.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/closed_loop.hpp"
#include "output_set.hpp"
#include "trace_writer.hpp"

namespace lt = lpv_tracker;
namespace fs = std::filesystem;

namespace {

const std::string kConfig = std::string(LPV_TRACKER_SOURCE_DIR) + "/config/";

/// trace.csv's header line: the column names, comma-separated (docs/outputs.md).
std::string trace_header() {
  std::string h;
  const auto& cols = lt::sim::trace_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) h += cols[i] + (i + 1 < cols.size() ? "," : "\n");
  return h;
}

// The in-memory writer of lpv_sim before streaming (commit 2a7bb22), kept here as the reference.
void reference_row(const lt::sim::TraceRow& r, std::string& out) {
  const double values[] = {r.t,           r.x,          r.y,        r.z,         r.psi,
                           r.theta_true,  r.theta_hat,  r.bias_hat, r.bias_true, r.theta_kf,
                           r.theta_accel, r.theta_gyro, r.x_r,      r.y_r,       r.psi_r,
                           r.v_r0,        r.v_r,        r.omega_r,  r.v_cmd,     r.omega_cmd,
                           r.e1,          r.e2,         r.e3,       r.p,         r.ground_speed,
                           r.wheel_left,  r.wheel_right};
  char buf[64];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, "%.9g,", v);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "%u,%d,%d,%d,%d,", static_cast<unsigned>(r.status),
                int(r.param_clamped), int(r.tilt_clamped), int(r.outside_polytope),
                int(r.push_active));
  out += buf;
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%d\n", r.roll_true, r.theta_incl, r.roll_incl,
                int(r.incl_slip));
  out += buf;
}

void reference_imu(const lt::sim::StampedImuSample& s, std::string& out) {
  const auto& f = s.measured.specific_force;
  const auto& w = s.measured.angular_rate;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.time, f.x(), f.y(),
                f.z(), w.x(), w.y(), w.z());
  out += buf;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(TraceStreaming, StreamedFilesEqualTheInMemoryOnesByteForByte) {
  lt::io::Scenario sc = lt::io::load_scenario_file(kConfig + "scenarios/short_test.yaml");
  sc.duration = 3.0;  // a short run, with the 15 deg hump
  lt::sim::ClosedLoopOptions o;
  o.gains = lt::io::load_gain_file(kConfig + "gains/paper.yaml").schedule;
  o.kalman.r = std::pow(0.15 / 9.81, 2);

  const fs::path out = fs::path(LPV_TRACKER_BINARY_DIR) / "tests" / "trace_streaming" / "run";
  fs::remove_all(out.parent_path());
  std::string trace = trace_header(), imu = "t,ax,ay,az,gx,gy,gz\n";
  std::size_t rows = 0;
  {
    lt::apps::OutputSet set(out.string(), {"trace.csv", "imu.csv"});
    // A small buffer: hundreds of writes, most of them ending inside a row.
    lt::apps::TraceWriter writer(set, 1000);
    lt::sim::ClosedLoop loop(sc, o);
    while (!loop.finished()) {
      const lt::sim::TraceRow& row = loop.step();
      writer.add(row, loop.last_imu_samples());
      reference_row(row, trace);
      for (const auto& s : loop.last_imu_samples()) reference_imu(s, imu);
      ++rows;
    }
    writer.close();
    set.publish();
  }
  ASSERT_EQ(rows, 300u);
  ASSERT_GT(trace.size(), 100u * 1000u);  // many buffer flushes
  const std::string streamed_trace = read(out / "trace.csv");
  const std::string streamed_imu = read(out / "imu.csv");
  EXPECT_EQ(streamed_trace.size(), trace.size());
  EXPECT_TRUE(streamed_trace == trace) << "trace.csv differs from the in-memory text";
  EXPECT_EQ(streamed_imu.size(), imu.size());
  EXPECT_TRUE(streamed_imu == imu) << "imu.csv differs from the in-memory text";
}

// Every kind of double prints as snprintf "%.9g" prints it (std::to_chars is specified so).
TEST(TraceStreaming, NumbersArePrintfsG9) {
  std::mt19937_64 rng(18);
  std::vector<double> values = {0.0,
                                -0.0,
                                1.0,
                                -1.5e-300,
                                4.9e-324,
                                1e300,
                                123456789.0,
                                1234567891.0,
                                0.1,
                                1e-5,
                                99999999.95,
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::quiet_NaN(),
                                -std::numeric_limits<double>::quiet_NaN()};
  std::uniform_real_distribution<double> exponent(-30, 30);
  for (int i = 0; i < 20000; ++i) {
    const double m = std::uniform_real_distribution<double>(-1, 1)(rng);
    values.push_back(m * std::pow(10.0, exponent(rng)));
    const std::uint64_t bits = rng();  // any bit pattern
    double any;
    std::memcpy(&any, &bits, sizeof any);
    values.push_back(any);
  }
  for (double v : values) {
    lt::sim::TraceRow row;
    row.x = v;
    row.roll_incl = v;
    row.status = 0xffffffffu;
    row.push_active = true;
    std::string got, want;
    lt::sim::append_csv(row, got);
    reference_row(row, want);
    ASSERT_EQ(got, want) << "value " << want;
  }
}

// The writer thread gets the rows in batches (trace_writer.hpp): rows and IMU samples in any
// proportion, more samples in one period than a batch holds, periods without samples, must come
// out in order, each exactly once, whatever the batches' boundaries and the threads' timing.
TEST(TraceStreaming, EveryRowAndSampleIsWrittenOnceInOrderAcrossBatches) {
  const fs::path out = fs::path(LPV_TRACKER_BINARY_DIR) / "tests" / "trace_batches" / "run";
  fs::remove_all(out.parent_path());
  std::string trace = trace_header(), imu = "t,ax,ay,az,gx,gy,gz\n";
  const std::size_t n_per_period[] = {0, 1, 2, 0, 3, lt::apps::TraceWriter::kBatchImuSamples + 7,
                                      1, 0, 0, 5, 2 * lt::apps::TraceWriter::kBatchImuSamples, 1};
  {
    lt::apps::OutputSet set(out.string(), {"trace.csv", "imu.csv"});
    lt::apps::TraceWriter writer(set, 777);
    std::vector<lt::sim::StampedImuSample> samples;
    std::uint64_t k = 0;
    for (std::size_t period = 0; period < 5 * lt::apps::TraceWriter::kBatchRows + 3; ++period) {
      lt::sim::TraceRow row;
      row.t = 0.01 * double(period);
      row.x = 1.0 / double(period + 1);
      row.status = static_cast<std::uint32_t>(period);
      samples.resize(n_per_period[period % std::size(n_per_period)]);
      for (lt::sim::StampedImuSample& s : samples) {
        s.time = double(k++) * 1e-3;
        s.measured.specific_force.x() = std::sqrt(double(k));
        s.measured.angular_rate.z() = -double(k);
      }
      writer.add(row, samples);
      reference_row(row, trace);
      for (const auto& s : samples) reference_imu(s, imu);
    }
    writer.close();
    set.publish();
  }
  EXPECT_TRUE(read(out / "trace.csv") == trace) << "trace.csv differs from the in-memory text";
  EXPECT_TRUE(read(out / "imu.csv") == imu) << "imu.csv differs from the in-memory text";
}

// A file the writer thread cannot write (here: past RLIMIT_FSIZE, EFBIG) stops the run with an
// error naming it, from add() or close() in the loop's thread; nothing is published.
TEST(TraceStreaming, AWriteFailureInTheWriterThreadReachesTheLoop) {
  const fs::path out = fs::path(LPV_TRACKER_BINARY_DIR) / "tests" / "trace_failure" / "run";
  fs::remove_all(out.parent_path());
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 20000;  // [B]: trace.csv passes it after about 100 rows
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string error;
  std::size_t rows_added = 0;
  {
    lt::apps::OutputSet set(out.string(), {"trace.csv", "imu.csv"});
    try {
      lt::apps::TraceWriter writer(set, 4096);
      lt::sim::TraceRow row;
      row.x = 0.123456789;
      const std::vector<lt::sim::StampedImuSample> samples(1);
      for (; rows_added < 100000; ++rows_added) writer.add(row, samples);
      writer.close();
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous_handler);
  EXPECT_NE(error.find("trace.csv: cannot write"), std::string::npos) << error;
  EXPECT_LT(rows_added, 100000u);  // the loop was stopped, not left to run on
  EXPECT_FALSE(fs::exists(out));
}

// A run that stops early (SIGINT, an error in the loop) destroys the writer without close():
// the thread stops, and the files do not count as written.
TEST(TraceStreaming, AWriterDestroyedWithoutCloseStopsItsThread) {
  const fs::path out = fs::path(LPV_TRACKER_BINARY_DIR) / "tests" / "trace_dropped" / "run";
  fs::remove_all(out.parent_path());
  lt::apps::OutputSet set(out.string(), {"trace.csv", "imu.csv"});
  {
    lt::apps::TraceWriter writer(set);
    const lt::sim::TraceRow row;
    const std::vector<lt::sim::StampedImuSample> samples(3);
    for (int i = 0; i < 1000; ++i) writer.add(row, samples);
  }
  EXPECT_THROW(set.publish(), std::logic_error);
}

}  // namespace
