// One decoded lidar return in the sensor frame (REP-103: x forward, y left, z up).
#pragma once

#include <cstdint>

namespace lidarwx {

/// Echo membership bits of a return (see docs/dual-return.md).
enum EchoBits : std::uint8_t {
  kEcho1 = 1U,     ///< strongest (or second strongest) return; every return in single modes
  kEcho2 = 2U,     ///< last return in dual mode
  kEchoBoth = 3U,  ///< identical dual pair: the strongest return is also the last
};

struct Point {
  std::int32_t x_mm;          ///< forward, millimetres (rounded)
  std::int32_t y_mm;          ///< left
  std::int32_t z_mm;          ///< up, vertical offset of the laser included
  std::uint32_t distance_mm;  ///< measured range along the beam (2 mm steps on VLP-16)
  std::uint16_t
      azimuth_cdeg;  ///< Velodyne azimuth after interpolation, 0..35999, clockwise from +x
  std::int16_t elevation_cdeg;  ///< beam elevation, positive up
  std::uint8_t laser;           ///< channel index in packet order, 0..15
  std::uint8_t echo;            ///< EchoBits
  std::uint8_t intensity;       ///< calibrated reflectivity byte as sent by the sensor
  std::uint8_t reserved;
};

}  // namespace lidarwx
