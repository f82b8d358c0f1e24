// Integer exponential smoothing, y += (x - y) * 2^-shift, for values reported on CAN
// (confidence, MOR, rain rate).
//
// Why this form: one state word per value, no division, no floating point, and a fixed
// step response: after n samples of a constant input the remaining error is
// (1 - 2^-shift)^n of the initial one (shift 2: 25 % after 5 samples, 5.6 % after 10).
// The state keeps 8 extra fraction bits so small differences still move it; the rounding
// shift rounds half up. Inputs are clamped to [0, 2^30).
#pragma once

#include <cstdint>

#include "lidarwx/fixed_point.hpp"

namespace lidarwx {

inline constexpr std::uint8_t kMaxSmoothingShift = 7;

class ExponentialSmoother {
 public:
  /// Forgets every sample; value() is 0 and has_value() false until the next add().
  void reset() {
    state_q8_ = 0;
    has_value_ = false;
  }
  /// The first sample after reset() is taken as is.
  void add(std::int32_t sample, std::uint8_t shift) {
    const std::int64_t x = std::int64_t{clamp<std::int32_t>(sample, 0, kMaxSample)} * 256;
    if (!has_value_) {
      state_q8_ = x;
      has_value_ = true;
      return;
    }
    const std::int64_t diff = x - state_q8_;
    state_q8_ += round_shift(diff, shift);
  }
  bool has_value() const { return has_value_; }
  /// Rounded to the input's unit.
  std::int32_t value() const { return static_cast<std::int32_t>(round_shift(state_q8_, 8)); }

 private:
  static constexpr std::int32_t kMaxSample = (std::int32_t{1} << 30) - 1;
  std::int64_t state_q8_ = 0;
  bool has_value_ = false;
};

}  // namespace lidarwx
