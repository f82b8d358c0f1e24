#include "lidarwx/roi_return_test.hpp"

namespace lidarwx {
namespace {

constexpr std::uint32_t kMaxRaw = 65535;

// Smallest raw distance in [0, kMaxRaw] where the monotone predicate holds (it is false
// below some distance and true from there on); kMaxRaw + 1 if it never holds.
template <class Predicate>
std::uint32_t first_true(Predicate holds) {
  std::uint32_t lo = 0;
  std::uint32_t hi = kMaxRaw + 1U;
  while (lo < hi) {  // at most 17 halvings
    const std::uint32_t mid = lo + (hi - lo) / 2U;
    if (holds(mid)) {
      hi = mid;
    } else {
      lo = mid + 1U;
    }
  }
  return lo;
}

}  // namespace

void RoiReturnTest::configure(const RoiBox& box, const LaserGeometry& geometry) {
  geometry_ = &geometry;
  x_min_ = static_cast<std::uint32_t>(box.x_min_mm);
  x_span_ = static_cast<std::uint32_t>(box.x_max_mm) - static_cast<std::uint32_t>(box.x_min_mm);
  y_min_ = static_cast<std::uint32_t>(box.y_min_mm);
  y_span_ = static_cast<std::uint32_t>(box.y_max_mm) - static_cast<std::uint32_t>(box.y_min_mm);
  // distance_mm = 2 * raw >= min_range_mm.
  const std::uint32_t min_range_raw = (box.min_range_mm + 1U) / 2U;
  for (std::uint32_t laser = 0; laser < vlp16::kLasers; ++laser) {
    // z(raw) is monotone: non-decreasing for a laser at or above the horizon, else
    // non-increasing. The raw distances inside both z faces form one interval.
    const bool rising = geometry.sin_q30[laser] >= 0;
    std::uint32_t lo = 0;
    std::uint32_t end = 0;  // one past the last
    if (rising) {
      lo = first_true(
          [&](std::uint32_t r) { return vlp16::z_mm(geometry, laser, r) >= box.z_min_mm; });
      end = first_true(
          [&](std::uint32_t r) { return vlp16::z_mm(geometry, laser, r) > box.z_max_mm; });
    } else {
      lo = first_true(
          [&](std::uint32_t r) { return vlp16::z_mm(geometry, laser, r) <= box.z_max_mm; });
      end = first_true(
          [&](std::uint32_t r) { return vlp16::z_mm(geometry, laser, r) < box.z_min_mm; });
    }
    lo = lo > min_range_raw ? lo : min_range_raw;
    BeamInterval& beam = beam_[laser];
    if (lo >= end || lo > kMaxRaw) {
      beam.min_raw = kMaxRaw + 1U;
      beam.span_raw = 0;
    } else {
      beam.min_raw = lo;
      beam.span_raw = end - 1U - lo;
    }
  }
}

}  // namespace lidarwx
