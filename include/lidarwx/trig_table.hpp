// Sine and cosine of integer centi-degree angles from a quarter-wave table that the
// compiler generates (constexpr) and the linker places in read-only memory.
//
// Format: Q1.30 (value * 2^30, rounded to nearest). Error <= 0.5 LSB = 4.7e-10.
// Table: 9001 int32 entries = 36 004 bytes of flash, no RAM.
#pragma once

#include <array>
#include <cstdint>

namespace lidarwx {

inline constexpr std::int32_t kTrigOne = 1 << 30;  // 1.0 in Q1.30
inline constexpr std::uint32_t kFullTurnCdeg = 36000;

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

}  // namespace detail

struct SinCos {
  std::int32_t sin_q30;
  std::int32_t cos_q30;
};

/// sin and cos of an angle in centi-degrees, 0..35999 (larger values are reduced once).
/// Time: O(1), three comparisons and two table reads.
constexpr SinCos sin_cos_cdeg(std::uint32_t cdeg) {
  if (cdeg >= kFullTurnCdeg) {
    cdeg %= kFullTurnCdeg;
  }
  const auto& t = detail::kQuarterSine;
  if (cdeg < 9000U) {
    return {t[cdeg], t[9000U - cdeg]};
  }
  if (cdeg < 18000U) {
    return {t[18000U - cdeg], -t[cdeg - 9000U]};
  }
  if (cdeg < 27000U) {
    return {-t[cdeg - 18000U], -t[27000U - cdeg]};
  }
  return {-t[36000U - cdeg], t[cdeg - 27000U]};
}

}  // namespace lidarwx
