// Sensor models the decoder knows, and their per-laser geometry in fixed point.
#pragma once

#include <array>
#include <cstdint>

#include "lidarwx/trig_table.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx {

enum class SensorModel : std::uint8_t {
  unknown = 0,
  vlp16,        ///< VLP-16 / Puck LITE: +-15 deg in 2 deg steps
  puck_hires,   ///< Puck Hi-Res: +-10 deg in 1.333 deg steps
  hdl32e,       ///< recognised by detection only; its data is not decoded
  unsupported,  ///< another Velodyne product byte (VLP-32, VLS-128...): not decoded
};

const char* to_string(SensorModel model);

/// Per-laser constants, indexed by channel in packet order (record k mod 16).
struct LaserGeometry {
  std::array<std::int16_t, vlp16::kLasers> elevation_cdeg;
  /// cos(elevation) and sin(elevation) in Q1.30.
  std::array<std::int32_t, vlp16::kLasers> cos_q30;
  std::array<std::int32_t, vlp16::kLasers> sin_q30;
  /// Vertical offset of the laser's origin (manual table 9-1) in units of 2 mm * 2^-30,
  /// i.e. the same scale as distance_raw * sin_q30, so it adds before one rounding.
  std::array<std::int64_t, vlp16::kLasers> vertical_offset_q;
  /// 1 / cos of the steepest laser, Q1.30: widens a horizontal range bound to a beam range.
  std::int32_t inverse_min_cos_q30;
};

/// Geometry of a decodable model; nullptr for unknown, hdl32e and unsupported.
const LaserGeometry* laser_geometry(SensorModel model);

namespace detail {

constexpr LaserGeometry make_geometry(const std::array<double, vlp16::kLasers>& elevation_deg,
                                      const std::array<double, vlp16::kLasers>& offset_mm) {
  LaserGeometry g{};
  double min_cos = 1.0;
  for (std::size_t k = 0; k < vlp16::kLasers; ++k) {
    const double e = elevation_deg[k];
    const double cdeg = e * 100.0;
    g.elevation_cdeg[k] = static_cast<std::int16_t>(cdeg >= 0.0 ? cdeg + 0.5 : cdeg - 0.5);
    constexpr double kPi = 3.14159265358979323846264338327950288;
    const double rad = e * kPi / 180.0;
    const double c = taylor_cos(rad);
    g.cos_q30[k] = round_to_q30(c);
    g.sin_q30[k] = round_to_q30(taylor_sin(rad));
    const double q = offset_mm[k] / 2.0 * static_cast<double>(kTrigOne);
    g.vertical_offset_q[k] = static_cast<std::int64_t>(q >= 0.0 ? q + 0.5 : q - 0.5);
    if (c < min_cos) {
      min_cos = c;
    }
  }
  g.inverse_min_cos_q30 = round_to_q30(1.0 / min_cos);
  return g;
}

}  // namespace detail

/// VLP-16: elevations and vertical offsets of the VLP-16 manual, table 9-1 (the offsets are
/// 41.91 mm x tan(-elevation), which reproduces every value of the table).
inline constexpr LaserGeometry kVlp16Geometry = detail::make_geometry(
    {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15},
    {11.2, -0.7, 9.7, -2.2, 8.1, -3.7, 6.6, -5.1, 5.1, -6.6, 3.7, -8.1, 2.2, -9.7, 0.7, -11.2});

/// Puck Hi-Res: +-10 deg in 4/3 deg steps, interleaved like the VLP-16. Vertical offsets
/// from the VLP-16 optics formula 41.91 mm * tan(-elevation) (not read from its manual).
inline constexpr LaserGeometry kPuckHiResGeometry = detail::make_geometry(
    {-10.0, 0.0 + 2.0 / 3.0, -8.0 - 2.0 / 3.0, 2.0, -7.0 - 1.0 / 3.0, 3.0 + 1.0 / 3.0, -6.0,
     4.0 + 2.0 / 3.0, -4.0 - 2.0 / 3.0, 6.0, -3.0 - 1.0 / 3.0, 7.0 + 1.0 / 3.0, -2.0,
     8.0 + 2.0 / 3.0, -2.0 / 3.0, 10.0},
    {7.39, -0.49, 6.39, -1.46, 5.39, -2.44, 4.40, -3.42, 3.42, -4.40, 2.44, -5.39, 1.46, -6.39,
     0.49, -7.39});

}  // namespace lidarwx
