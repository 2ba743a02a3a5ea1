// sim::write_g9 (include/lpv_tracker/sim/decimal_g9.hpp): the characters of printf's "%.9g", on
// its fast path (1e-4 <= |v| < 1e9) and on the library path around it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "lpv_tracker/sim/decimal_g9.hpp"

namespace {

std::string g9(double v) {
  char buf[32];
  return std::string(buf, lpv_tracker::sim::write_g9(buf, v));
}

std::string printf_g9(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

TEST(DecimalG9, KnownAnswers) {
  EXPECT_EQ(g9(0.0), "0");
  EXPECT_EQ(g9(-0.0), "-0");
  EXPECT_EQ(g9(1.0), "1");
  EXPECT_EQ(g9(-2.5), "-2.5");
  EXPECT_EQ(g9(0.001), "0.001");
  EXPECT_EQ(g9(0.0001), "0.0001");
  EXPECT_EQ(g9(0.00001), "1e-05");
  EXPECT_EQ(g9(123456789.0), "123456789");
  EXPECT_EQ(g9(1234567890.0), "1.23456789e+09");
  EXPECT_EQ(g9(0.1), "0.1");
  EXPECT_EQ(g9(1.0 / 3.0), "0.333333333");
  EXPECT_EQ(g9(999999999.5), "1e+09");      // rounds up into exponential notation
  EXPECT_EQ(g9(99999999.95), "100000000");  // rounds up one digit longer, still fixed
  EXPECT_EQ(g9(123456789.5), "123456790");  // a tie: to the even digit
  EXPECT_EQ(g9(123456788.5), "123456788");
  EXPECT_EQ(g9(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(g9(-std::numeric_limits<double>::infinity()), "-inf");
}

// Every class of value a trace holds, and the boundaries of the fast path, against snprintf.
TEST(DecimalG9, MatchesPrintfOnMillionsOfValues) {
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-8, 11);
  int mismatches = 0;
  long checked = 0;
  const auto check = [&](double v) {
    ++checked;
    const std::string want = printf_g9(v);
    const std::string got = g9(v);
    if (got != want && ++mismatches <= 10)
      ADD_FAILURE() << std::hexfloat << v << ": " << got << " vs printf " << want;
  };
  for (int i = 0; i < 1000000; ++i) check(unit(rng) * std::pow(10.0, decade(rng)));
  // Decimal-looking values (times, set points) and exact ties at the ninth digit.
  for (int i = 0; i < 300000; ++i) check(static_cast<double>(rng() % 2000000000) * 1e-6);
  for (int i = 0; i < 300000; ++i)
    check(std::ldexp(static_cast<double>(rng() % (std::uint64_t{1} << 40)), -(int)(rng() % 60)));
  for (int i = 0; i < 200000; ++i) check((static_cast<double>(rng() % 1000000000) + 0.5) * 0.1);
  // Neighbours of the fast path's edges and of every power of ten inside it.
  for (double edge = 1e-5; edge < 2e9; edge *= 10.0)
    for (double v : {edge, std::nextafter(edge, 0.0), std::nextafter(edge, 1e300)})
      for (double s : {v, -v, v * 0.99999999995, v * 1.00000000005}) check(s);
  for (int b = -16; b <= 31; ++b)
    for (double v : {std::ldexp(1.0, b), std::nextafter(std::ldexp(1.0, b), 0.0)}) check(v);
  EXPECT_EQ(mismatches, 0) << "of " << checked;
}

}  // namespace
