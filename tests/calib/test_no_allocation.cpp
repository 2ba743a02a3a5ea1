// The likelihood evaluation (the core's KalmanPitchFilter with ceres::Jet over a recording)
// allocates nothing: a count of global operator new calls (replaced for this test binary;
// it only counts) stays unchanged across a Jet evaluation.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>

#include "calib_test_support.hpp"
#include "lpv_tracker/calibration/innovation_likelihood.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_news{0};

void* counted(std::size_t n, std::size_t align) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_news;
  void* p = nullptr;
  if (posix_memalign(&p, std::max(align, sizeof(void*)), n == 0 ? 1 : n) != 0)
    throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) {
  return counted(n, alignof(std::max_align_t));
}
void* operator new[](std::size_t n) {
  return counted(n, alignof(std::max_align_t));
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counted(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted(n, std::size_t(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted(n, alignof(std::max_align_t));
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted(n, alignof(std::max_align_t));
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace lc = lpv_tracker::calibration;

TEST(NoAllocation, JetLikelihoodEvaluationAllocatesNothing) {
  lc::test::TiltTable c;
  c.duration = 5.0;
  const lc::test::Synthetic s = lc::test::make_tilt_table(c);
  const lc::ImuSequence seq{s.recording.samples.data(), s.recording.samples.size(),
                            s.recording.period};
  const lc::InnovationNegLogLikelihood nll(seq, lpv_tracker::KalmanPitchConfig<double>{});
  using Jet = ceres::Jet<double, 3>;
  Jet p[3] = {Jet(std::log(1e-4), 0), Jet(std::log(1e-6), 1), Jet(0.02, 2)};
  Jet cost;
  g_news = 0;
  g_counting = true;
  const bool ok = nll(p, &cost);
  g_counting = false;
  EXPECT_TRUE(ok);
  EXPECT_EQ(g_news.load(), 0);
  // The counter works: an allocation is seen.
  g_counting = true;
  delete new int(3);
  g_counting = false;
  EXPECT_EQ(g_news.load(), 1);
}
