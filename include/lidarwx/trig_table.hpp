// Sine and cosine of integer centi-degree angles, Q1.30 (value * 2^30, rounded to
// nearest; error <= 0.5 LSB = 4.7e-10), from one of two schemes that return the same bits
// for every angle (static_assert below, and tests/device/test_trig_table.cpp):
//
// - full table (default on hosted builds): the quarter-wave table kQuarterSine, 9001 int32
//   entries = 36 004 bytes of flash; a lookup is one table read.
// - compact (LIDARWX_COMPACT_TRIG, CMake option of the same name, ON by default on
//   bare-metal builds): angle addition sin(a + b) = sin a - sin a (1 - cos b) + cos a sin b
//   with a = the start of a 64-entry segment and b = the offset in it, in 32 x 32 -> 64-bit
//   integer products, rounded down to within 1 LSB below the table value, plus one stored
//   correction bit per entry. 141 + 141 + 64 + 64 + 282 words = 3 408 bytes of flash.
//
// kQuarterSine stays the constexpr reference in both: the compact tables are generated
// from it and checked against it at compile time; the compact build never reads it at run
// time, so the linker does not emit it.
#pragma once

#include <array>
#include <cstdint>

namespace lidarwx {

inline constexpr std::int32_t kTrigOne = 1 << 30;  // 1.0 in Q1.30
inline constexpr std::uint32_t kFullTurnCdeg = 36000;
#if defined(LIDARWX_COMPACT_TRIG)
inline constexpr bool kCompactTrig = true;  // sin_cos_cdeg uses the compact tables
#else
inline constexpr bool kCompactTrig = false;
#endif

namespace detail {

// Taylor series on [0, pi/4]: terms fall below 1e-20 long before n = 30.
constexpr double taylor_sin(double x) {
  double term = x;
  double sum = x;
  for (int n = 1; n < 15; ++n) {
    term *= -x * x / static_cast<double>((2 * n) * (2 * n + 1));
    sum += term;
  }
  return sum;
}

constexpr double taylor_cos(double x) {
  double term = 1.0;
  double sum = 1.0;
  for (int n = 1; n < 15; ++n) {
    term *= -x * x / static_cast<double>((2 * n - 1) * (2 * n));
    sum += term;
  }
  return sum;
}

constexpr std::int32_t round_to_q30(double value) {
  const double scaled = value * static_cast<double>(kTrigOne);
  return static_cast<std::int32_t>(scaled >= 0.0 ? scaled + 0.5 : scaled - 0.5);
}

constexpr std::array<std::int32_t, 9001> make_quarter_sine() {
  std::array<std::int32_t, 9001> table{};
  constexpr double kPi = 3.14159265358979323846264338327950288;
  for (int cdeg = 0; cdeg <= 9000; ++cdeg) {
    const double value = cdeg <= 4500
                             ? taylor_sin(static_cast<double>(cdeg) * kPi / 18000.0)
                             : taylor_cos(static_cast<double>(9000 - cdeg) * kPi / 18000.0);
    table[static_cast<std::size_t>(cdeg)] = round_to_q30(value);
  }
  return table;
}

inline constexpr std::array<std::int32_t, 9001> kQuarterSine = make_quarter_sine();

// ---- compact scheme ----------------------------------------------------------------------
// Entry k (0..9000) = segment j = k / 64 (0..140), offset d = k % 64. Per segment:
// sin(64 j) in Q46 and cos(64 j) in Q31; per offset: sin(d) in Q38 and 1 - cos(d) in Q46
// (angles in centi-degrees). All fit their unsigned types (asserted below). The estimate
//   p = S46 + (C31 * SD38 >> 23) - ((S46 >> 15) * CD46 >> 31)      (Q46)
// is within 2^-9 LSB of the value the reference rounds; (p + 2^14) >> 16 = floor(p + 1/4)
// is the reference value or one below it, and the correction bit adds the difference.
inline constexpr unsigned kCompactSegmentShift = 6;
inline constexpr std::uint32_t kCompactSegment = 1U << kCompactSegmentShift;
inline constexpr std::size_t kCompactSegments = 9000 / kCompactSegment + 1;  // 141
inline constexpr std::size_t kCompactBitWords = (9001 + 31) / 32;            // 282

struct CompactCoarse {
  std::array<std::uint64_t, kCompactSegments> sin_q46;
  std::array<std::uint32_t, kCompactSegments> cos_q31;
};
struct CompactFine {
  std::array<std::uint32_t, kCompactSegment> sin_q38;
  std::array<std::uint32_t, kCompactSegment> one_minus_cos_q46;
};

constexpr double kCompactPi = 3.14159265358979323846264338327950288;

constexpr std::uint64_t round_to_unsigned(double value, double scale) {
  const double half_up = value * scale + 0.5;  // value >= 0: round half up
  return static_cast<std::uint64_t>(half_up);
}

// 1 - cos x without cancellation, x <= 0.011 rad: x^2/2 - x^4/24 + ...
constexpr double taylor_one_minus_cos(double x) {
  double term = x * x / 2.0;
  double sum = term;
  for (int n = 2; n < 10; ++n) {
    term *= -x * x / static_cast<double>((2 * n - 1) * (2 * n));
    sum += term;
  }
  return sum;
}

constexpr double sin_of_cdeg(std::uint32_t cdeg) {
  return cdeg <= 4500 ? taylor_sin(static_cast<double>(cdeg) * kCompactPi / 18000.0)
                      : taylor_cos(static_cast<double>(9000 - cdeg) * kCompactPi / 18000.0);
}

constexpr CompactCoarse make_compact_coarse() {
  CompactCoarse c{};
  constexpr double kQ46 = 70368744177664.0;  // 2^46
  constexpr double kQ31 = 2147483648.0;      // 2^31
  for (std::size_t j = 0; j < kCompactSegments; ++j) {
    const auto cdeg = static_cast<std::uint32_t>(j) * kCompactSegment;  // <= 8960
    c.sin_q46[j] = round_to_unsigned(sin_of_cdeg(cdeg), kQ46);
    c.cos_q31[j] = static_cast<std::uint32_t>(round_to_unsigned(sin_of_cdeg(9000 - cdeg), kQ31));
  }
  return c;
}

constexpr CompactFine make_compact_fine() {
  CompactFine f{};
  constexpr double kQ38 = 274877906944.0;    // 2^38
  constexpr double kQ46 = 70368744177664.0;  // 2^46
  for (std::uint32_t d = 0; d < kCompactSegment; ++d) {
    const double rad = static_cast<double>(d) * kCompactPi / 18000.0;
    f.sin_q38[d] = static_cast<std::uint32_t>(round_to_unsigned(taylor_sin(rad), kQ38));
    f.one_minus_cos_q46[d] =
        static_cast<std::uint32_t>(round_to_unsigned(taylor_one_minus_cos(rad), kQ46));
  }
  return f;
}

inline constexpr CompactCoarse kCompactCoarse = make_compact_coarse();
inline constexpr CompactFine kCompactFine = make_compact_fine();

// The estimate without the correction bit: the reference value or one below it.
constexpr std::int32_t compact_estimate(std::uint32_t k) {
  const std::uint32_t j = k >> kCompactSegmentShift;
  const std::uint32_t d = k & (kCompactSegment - 1U);
  const std::uint64_t s46 = kCompactCoarse.sin_q46[j];
  const auto s31 = static_cast<std::uint32_t>(s46 >> 15U);  // <= 2^31
  const std::uint64_t plus =
      (static_cast<std::uint64_t>(kCompactCoarse.cos_q31[j]) * kCompactFine.sin_q38[d]) >> 23U;
  const std::uint64_t minus =
      (static_cast<std::uint64_t>(s31) * kCompactFine.one_minus_cos_q46[d]) >> 31U;
  return static_cast<std::int32_t>((s46 + plus - minus + (1U << 14U)) >> 16U);
}

constexpr std::array<std::uint32_t, kCompactBitWords> make_compact_bits() {
  std::array<std::uint32_t, kCompactBitWords> bits{};
  for (std::uint32_t k = 0; k <= 9000; ++k) {
    if (kQuarterSine[k] != compact_estimate(k)) {
      bits[k / 32] |= 1U << (k % 32);
    }
  }
  return bits;
}

inline constexpr std::array<std::uint32_t, kCompactBitWords> kCompactBits = make_compact_bits();

/// Entry k (0..9000) of the quarter-wave table, from the compact tables.
constexpr std::int32_t compact_quarter_sine(std::uint32_t k) {
  return compact_estimate(k) + static_cast<std::int32_t>((kCompactBits[k / 32] >> (k % 32)) & 1U);
}

// The products and the sum fit: the largest table values are below the type limits.
static_assert(kCompactCoarse.sin_q46[kCompactSegments - 1] < (std::uint64_t{1} << 47U));
static_assert(kCompactFine.sin_q38[kCompactSegment - 1] < 4294967295U);
static_assert(kCompactFine.one_minus_cos_q46[kCompactSegment - 1] < 4294967295U);

// The proof: the compact scheme returns the reference value for every entry, i.e. the
// estimate is never more than one below it and never above it.
constexpr bool compact_matches_reference() {
  for (std::uint32_t k = 0; k <= 9000; ++k) {
    const std::int32_t diff = kQuarterSine[k] - compact_estimate(k);
    if ((diff != 0 && diff != 1) || compact_quarter_sine(k) != kQuarterSine[k]) {
      return false;
    }
  }
  return true;
}
static_assert(compact_matches_reference(),
              "the compact trig tables reproduce kQuarterSine for all 9001 entries");

}  // namespace detail

struct SinCos {
  std::int32_t sin_q30;
  std::int32_t cos_q30;
};

namespace detail {

struct FullTableQuarter {
  static constexpr std::int32_t at(std::uint32_t k) { return kQuarterSine[k]; }
};
struct CompactQuarter {
  static constexpr std::int32_t at(std::uint32_t k) { return compact_quarter_sine(k); }
};

template <typename Quarter>
constexpr SinCos sin_cos_from_quarter(std::uint32_t cdeg) {
  if (cdeg >= kFullTurnCdeg) {
    cdeg %= kFullTurnCdeg;
  }
  if (cdeg < 9000U) {
    return {Quarter::at(cdeg), Quarter::at(9000U - cdeg)};
  }
  if (cdeg < 18000U) {
    return {Quarter::at(18000U - cdeg), -Quarter::at(cdeg - 9000U)};
  }
  if (cdeg < 27000U) {
    return {-Quarter::at(cdeg - 18000U), -Quarter::at(27000U - cdeg)};
  }
  return {-Quarter::at(36000U - cdeg), Quarter::at(cdeg - 27000U)};
}

}  // namespace detail

/// sin and cos from the full quarter-wave table (36 KB of flash, one read each).
constexpr SinCos sin_cos_cdeg_full_table(std::uint32_t cdeg) {
  return detail::sin_cos_from_quarter<detail::FullTableQuarter>(cdeg);
}

/// sin and cos from the compact tables (3.4 KB): the same bits as sin_cos_cdeg_full_table.
constexpr SinCos sin_cos_cdeg_compact(std::uint32_t cdeg) {
  return detail::sin_cos_from_quarter<detail::CompactQuarter>(cdeg);
}

/// sin and cos of an angle in centi-degrees, 0..35999 (larger values are reduced once).
/// Time: O(1), three comparisons and two quarter-wave lookups (full table or compact, per
/// LIDARWX_COMPACT_TRIG; the same result either way).
constexpr SinCos sin_cos_cdeg(std::uint32_t cdeg) {
  if constexpr (kCompactTrig) {
    return sin_cos_cdeg_compact(cdeg);
  } else {
    return sin_cos_cdeg_full_table(cdeg);
  }
}

}  // namespace lidarwx
