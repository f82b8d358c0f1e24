// An independent, straightforward double-precision VLP-16 decoder for tests. It shares
// no code with the library (std::sin/std::cos, its own tables), so agreement means both
// follow docs/protocol-facts.md and docs/dual-return.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lidarwx::test {

struct ReferencePoint {
  double x, y, z;         // metres, REP-103, vertical offset included
  double distance;        // metres
  double azimuth_deg;     // Velodyne azimuth after interpolation, [0, 360)
  double elevation_deg;
  int laser;              // 0..15, packet order
  int echo;               // 1 strongest/single, 2 last, 3 both (identical dual pair)
  int intensity;
};

/// Decodes one 1206-byte payload with the given elevation table (16 values, degrees).
/// Returns no point for packets the library would reject.
std::vector<ReferencePoint> reference_decode(const std::uint8_t* payload, std::size_t size,
                                             const double* elevation_deg);

/// VLP-16 elevations (deg) in packet order.
extern const double kReferenceVlp16Elevation[16];

}  // namespace lidarwx::test
