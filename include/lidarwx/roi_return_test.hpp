// Exact ROI membership of a raw return, for the decoder's hot path: the same answer as
// RoiBox::contains(vlp16::make_point(...)), bit for bit, with less work per return.
//
// Why it is cheaper: a laser's height z and its beam range depend on the raw distance
// only, and z is monotone in it, so the box's z faces and its minimum range become one
// interval of raw distances per laser, found once at configure(). Per return only the
// horizontal position is computed (the x and y faces), and z only for a return inside.
//
// Memory: 16 x 8 bytes of intervals and the box's x and y faces. configure(): O(16 x 17)
// evaluations of the z formula (binary searches), init only; integer only.
#pragma once

#include <array>
#include <cstdint>

#include "lidarwx/point.hpp"
#include "lidarwx/roi.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx {

class RoiReturnTest {
 public:
  void configure(const RoiBox& box, const LaserGeometry& geometry);

  /// Writes vlp16::make_point(geometry, laser, distance_raw, intensity, azimuth_cdeg,
  /// echo) to *p and returns true when that point lies in the box; false (and *p partly
  /// written) otherwise. laser 0..15. Time: O(1), two or three 64-bit products.
  bool inside(std::uint32_t laser, std::uint16_t distance_raw, std::uint8_t intensity,
              std::uint16_t azimuth_cdeg, std::uint8_t echo, Point& p) const {
    const BeamInterval& beam = beam_[laser];
    if (std::uint32_t{distance_raw} - beam.min_raw > beam.span_raw) {
      return false;  // outside the z faces or nearer than the minimum range
    }
    const SinCos sc = sin_cos_cdeg(azimuth_cdeg);
    const std::int64_t rho = vlp16::horizontal_q(*geometry_, laser, distance_raw);
    p.x_mm = vlp16::x_mm(rho, sc);
    if (static_cast<std::uint32_t>(p.x_mm) - x_min_ > x_span_) {
      return false;
    }
    p.y_mm = vlp16::y_mm(rho, sc);
    if (static_cast<std::uint32_t>(p.y_mm) - y_min_ > y_span_) {
      return false;
    }
    p.z_mm = vlp16::z_mm(*geometry_, laser, distance_raw);
    p.distance_mm = 2U * std::uint32_t{distance_raw};
    p.azimuth_cdeg = azimuth_cdeg;
    p.elevation_cdeg = geometry_->elevation_cdeg[laser];
    p.laser = static_cast<std::uint8_t>(laser);
    p.echo = echo;
    p.intensity = intensity;
    return true;
  }

 private:
  /// Raw distances d with min_raw <= d <= min_raw + span_raw (unsigned: one comparison).
  /// An empty interval has min_raw = 2^16, beyond every distance.
  struct BeamInterval {
    std::uint32_t min_raw = 0;
    std::uint32_t span_raw = 0;
  };

  const LaserGeometry* geometry_ = &kVlp16Geometry;
  std::array<BeamInterval, vlp16::kLasers> beam_{};
  std::uint32_t x_min_ = 0, x_span_ = 0;  ///< the box's x faces, as RoiBox::contains tests
  std::uint32_t y_min_ = 0, y_span_ = 0;
};

}  // namespace lidarwx
