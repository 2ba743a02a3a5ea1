// A double written as printf's "%.9g" writes it (9 significant digits, round half to even on
// the exact binary value, trailing zeros dropped), the number format of trace.csv and imu.csv
// (docs/outputs.md). std::to_chars with a precision gives the same characters but costs about
// 150-250 ns a value here; this fast path, exact integer arithmetic for 1e-4 <= |v| < 1e9 (the
// fixed-notation range of %.9g, where nearly every trace value lies), costs about a third of
// that. Everything else (zero, tiny, huge, non-finite) goes to std::to_chars. Pinned against
// snprintf by tests/unit/test_decimal_g9.cpp.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>

namespace lpv_tracker {
namespace sim {

namespace detail {
__extension__ typedef unsigned __int128 uint128;  // GCC and Clang on 64-bit targets
}  // namespace detail

/// Writes `v` as "%.9g" at `out` (at most 16 characters) and returns the end; no terminator.
inline char* write_g9(char* out, double v) noexcept {
  const auto library = [&] {
    return std::to_chars(out, out + 16, v, std::chars_format::general, 9).ptr;
  };
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  // 2^-14 <= |v| < 2^30 holds [1e-4, 1e9); |v| = mantissa 2^exponent2 exactly.
  if (biased < 1023 - 14 || biased >= 1023 + 30) return library();
  const std::uint64_t mantissa = (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1} << 52);
  const int shift = 1075 - biased;  // -exponent2, in [23, 66]
  static constexpr std::uint64_t kPow10[] = {1,          10,          100,          1000,
                                             10000,      100000,      1000000,      10000000,
                                             100000000,  1000000000,  10000000000,  100000000000,
                                             1000000000000};
  // Decimal exponent e (10^e <= |v| < 10^(e+1)), first from the binary one (exact or one low),
  // then checked: the nine leading digits are |v| 10^(8-e), an integer part in [1e8, 1e9).
  int e = ((biased - 1023) * 78913) >> 18;  // floor((biased - 1023) log10 2)
  detail::uint128 scaled = 0;
  std::uint64_t digits9 = 0;
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (8 - e < 0 || 8 - e > 12) return library();
    scaled = static_cast<detail::uint128>(mantissa) * kPow10[8 - e];  // < 2^93: exact
    digits9 = static_cast<std::uint64_t>(scaled >> shift);
    if (digits9 < 1000000000) break;
    ++e;
  }
  if (digits9 < 100000000 || digits9 >= 1000000000) return library();
  // Round half to even on the exact remainder.
  const detail::uint128 one = 1;
  const detail::uint128 remainder = scaled & ((one << shift) - 1);
  const detail::uint128 half = one << (shift - 1);
  auto d = static_cast<std::uint32_t>(digits9);
  if (remainder > half || (remainder == half && (d & 1))) ++d;
  if (d == 1000000000) {  // 999999999.5 rounded up: one more digit before the point
    d = 100000000;
    ++e;
  }
  if (e < -4 || e > 8) return library();  // %.9g's exponential notation

  char digits[9];
  static constexpr char kPairs[] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  digits[0] = static_cast<char>('0' + d / 100000000);
  d %= 100000000;
  for (int i = 7; i >= 1; i -= 2) {
    const std::uint32_t pair = d % 100;
    d /= 100;
    digits[i] = kPairs[2 * pair];
    digits[i + 1] = kPairs[2 * pair + 1];
  }
  int n = 9;
  while (n > 1 && digits[n - 1] == '0') --n;  // no trailing zeros (no '#' flag)

  char* p = out;
  if (bits >> 63) *p++ = '-';
  if (e >= 0) {
    for (int i = 0; i <= e; ++i) *p++ = i < n ? digits[i] : '0';
    if (n > e + 1) {
      *p++ = '.';
      for (int i = e + 1; i < n; ++i) *p++ = digits[i];
    }
  } else {
    *p++ = '0';
    *p++ = '.';
    for (int i = 0; i < -e - 1; ++i) *p++ = '0';
    for (int i = 0; i < n; ++i) *p++ = digits[i];
  }
  return p;
}

}  // namespace sim
}  // namespace lpv_tracker
