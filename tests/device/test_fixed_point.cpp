// fixed_point.hpp against exact references: round_shift with 128-bit arithmetic over the
// whole int64 range and every shift, saturate and the saturating counters at their limits.
#include "lidarwx/fixed_point.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace lidarwx {
namespace {

// floor((v + 2^(s-1)) / 2^s) without overflow: the rounding every unit relies on.
std::int64_t reference_round_shift(std::int64_t v, unsigned s) {
  if (s == 0U) {
    return v;
  }
  const __int128 half = static_cast<__int128>(1) << (s - 1U);
  const __int128 num = static_cast<__int128>(v) + half;
  const __int128 den = static_cast<__int128>(1) << s;
  __int128 q = num / den;  // truncates towards zero: make it a floor
  if (num % den != 0 && num < 0) {
    q -= 1;
  }
  return static_cast<std::int64_t>(q);
}

TEST(FixedPoint, RoundShiftIsExactOverTheWholeRangeAndEveryShift) {
  std::vector<std::int64_t> values = {0, 1, -1, 2, -2, 3, -3, INT64_MAX, INT64_MIN,
                                      INT64_MAX - 1, INT64_MIN + 1};
  for (unsigned b = 0; b < 63U; ++b) {  // around every power of two, both signs
    const std::int64_t p = std::int64_t{1} << b;
    for (const std::int64_t d : {-1, 0, 1}) {
      values.push_back(p + d);
      values.push_back(-p + d);
    }
  }
  std::mt19937_64 rng(14);
  for (int i = 0; i < 20000; ++i) {
    values.push_back(static_cast<std::int64_t>(rng()));
  }
  for (unsigned s = 0; s < 64U; ++s) {
    for (const std::int64_t v : values) {
      ASSERT_EQ(round_shift(v, s), reference_round_shift(v, s)) << "v " << v << " s " << s;
    }
  }
  EXPECT_EQ(round_shift(5, 1), 3);    // 2.5 -> 3: halves go up
  EXPECT_EQ(round_shift(-5, 1), -2);  // -2.5 -> -2
  EXPECT_EQ(round_shift(-6, 2), -1);  // -1.5 -> -1
}

TEST(FixedPoint, SaturateClampsToTheTargetType) {
  EXPECT_EQ(saturate<std::int32_t>(std::int64_t{INT32_MAX} + 1), INT32_MAX);
  EXPECT_EQ(saturate<std::int32_t>(std::int64_t{INT32_MIN} - 1), INT32_MIN);
  EXPECT_EQ(saturate<std::int32_t>(INT64_MIN), INT32_MIN);
  EXPECT_EQ(saturate<std::int32_t>(-7), -7);
  EXPECT_EQ(saturate<std::uint16_t>(70000U), 65535U);
  EXPECT_EQ(saturate<std::uint16_t>(-1), 0U);
  EXPECT_EQ(saturate<std::uint16_t>(std::int32_t{65535}), 65535U);
  EXPECT_EQ(saturate<std::uint32_t>(UINT64_MAX), UINT32_MAX);
  EXPECT_EQ(saturate<std::uint32_t>(std::uint64_t{UINT32_MAX}), UINT32_MAX);
  EXPECT_EQ(saturate<std::uint8_t>(256U), 255U);
  EXPECT_EQ(saturate<std::int8_t>(-129), -128);
  EXPECT_EQ(clamp<std::int64_t>(5000, 0, 4095), 4095);
  EXPECT_EQ(clamp<std::int64_t>(-1, 0, 4095), 0);
  EXPECT_EQ(clamp<std::int64_t>(17, 0, 4095), 17);
}

TEST(FixedPoint, CountersStopAtTheirMaximum) {
  std::uint32_t c = UINT32_MAX - 1U;
  count_up(c);
  EXPECT_EQ(c, UINT32_MAX);
  count_up(c);
  EXPECT_EQ(c, UINT32_MAX);
  std::uint8_t small = 254U;
  count_up(small);
  count_up(small);
  EXPECT_EQ(small, 255U);
  std::uint32_t sum = 10U;
  add_saturating(sum, 5U);
  EXPECT_EQ(sum, 15U);
  add_saturating(sum, UINT32_MAX - 16U);
  EXPECT_EQ(sum, UINT32_MAX - 1U);
  add_saturating(sum, 2U);
  EXPECT_EQ(sum, UINT32_MAX);
}

}  // namespace
}  // namespace lidarwx
