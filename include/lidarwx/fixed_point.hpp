// The fixed-point arithmetic of the whole device library: rounding shifts, saturation and
// saturating counters. Every unit uses these; none writes its own.
//
// Naming rule, for every name in the library: a suffix `_qN` means the stored integer is
// the value times 2^N, that is N fractional bits. The integer bits are what the type leaves:
// `std::int32_t z_q16` is Q15.16 (sign, 15 integer bits, 16 fractional), `std::uint16_t
// confidence_q16` is Q0.16, `std::uint32_t u_q16` is Q16.16, `std::int64_t d2_q32` is
// Q31.32. A suffix naming a unit (`_mm`, `_cdeg`, `_us`, `_m`) is an integer in that unit.
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

namespace lidarwx {

/// v / 2^s rounded to nearest, halves up (towards +infinity), s in [0, 63]. Exact for every
/// int64 v: no headroom is needed, unlike (v + 2^(s-1)) >> s, which equals it wherever that
/// does not overflow. Right shifts of negative values are arithmetic (guaranteed since C++20,
/// and by GCC and Clang on every target in C++17).
constexpr std::int64_t round_shift(std::int64_t v, unsigned s) {
  // Halving last: floor(v / 2^(s-1)) + 1 cannot overflow for s >= 2, and costs no more than
  // the add-then-shift form (whose 2^(s-1) is an extra 64-bit constant).
  if (s == 0U) {
    return v;
  }
  if (s == 1U) {
    return (v >> 1) + (v & 1);
  }
  return ((v >> (s - 1U)) + 1) >> 1;
}

/// v clamped to the range of To (an integer type of at most 32 bits).
template <typename To, typename From>
constexpr To saturate(From v) {
  static_assert(std::is_integral_v<To> && std::is_integral_v<From> && sizeof(To) <= 4,
                "saturate: integer types, target of at most 32 bits");
  constexpr To lo = std::numeric_limits<To>::min();
  constexpr To hi = std::numeric_limits<To>::max();
  if constexpr (std::is_signed_v<From>) {
    if (static_cast<std::int64_t>(v) < static_cast<std::int64_t>(lo)) {
      return lo;
    }
    if (static_cast<std::int64_t>(v) > static_cast<std::int64_t>(hi)) {
      return hi;
    }
  } else {
    if (static_cast<std::uint64_t>(v) > static_cast<std::uint64_t>(hi)) {
      return hi;
    }
  }
  return static_cast<To>(v);
}

/// v clamped to [lo, hi] (lo <= hi).
template <typename T>
constexpr T clamp(T v, T lo, T hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

/// Monotonic counter increment that stops at the maximum instead of wrapping.
template <typename T>
constexpr void count_up(T& counter) {
  static_assert(std::is_unsigned_v<T>, "counters are unsigned");
  if (counter != std::numeric_limits<T>::max()) {
    ++counter;
  }
}

/// counter += n, stopping at the maximum instead of wrapping.
constexpr void add_saturating(std::uint32_t& counter, std::uint32_t n) {
  counter = n > UINT32_MAX - counter ? UINT32_MAX : counter + n;
}

}  // namespace lidarwx
