// Straightforward double-precision VLP-16 decoder used as the tests' reference.
//
// Written from docs/protocol-facts.md section 1 and docs/dual-return.md only: it reads the
// bytes itself, keeps its own tables and uses std::sin / std::cos. It calls nothing from
// the library, so an agreement between the two is evidence that both follow the documents,
// not that one copies the other.
#include "support/reference_decoder.hpp"

#include <cmath>

namespace lidarwx::test {

// protocol-facts 1.4, packet order.
const double kReferenceVlp16Elevation[16] = {-15.0, 1.0, -13.0, 3.0,  -11.0, 5.0,  -9.0, 7.0,
                                             -7.0,  9.0, -5.0,  11.0, -3.0,  13.0, -1.0, 15.0};

namespace {

// Layout (protocol-facts 1.1).
constexpr std::size_t kPayloadBytes = 1206;
constexpr int kBlocks = 12;
constexpr int kBytesPerBlock = 100;
constexpr int kRecords = 32;
constexpr unsigned kFlagByte0 = 0xFF;  // block flag on the wire: FF EE
constexpr unsigned kFlagByte1 = 0xEE;
constexpr int kTurn = 36000;  // centi-degrees
constexpr std::size_t kTimestampAt = 1200;
constexpr std::size_t kModeAt = 1204;
constexpr unsigned kModeStrongest = 0x37;
constexpr unsigned kModeLast = 0x38;
constexpr unsigned kModeDual = 0x39;
constexpr unsigned long kHourUs = 3600000000UL;
constexpr double kMetresPerUnit = 0.002;
// The largest block-to-block azimuth step the library accepts by default
// (PipelineConfig::max_step_cdeg); a packet with a larger step is rejected.
constexpr int kMaxStepCdeg = 200;

// The manual's vertical correction per channel, mm (protocol-facts 1.4, Table 9-1).
constexpr double kVlp16VerticalOffsetMm[16] = {11.2, -0.7, 9.7, -2.2, 8.1, -3.7, 6.6, -5.1,
                                               5.1,  -6.6, 3.7, -8.1, 2.2, -9.7, 0.7, -11.2};
// Optics formula that reproduces Table 9-1: offset = 41.91 mm * tan(-elevation).
constexpr double kFocalDistanceM = 0.04191;
constexpr double kPi = 3.14159265358979323846;

unsigned u16(const std::uint8_t* p) {
  return static_cast<unsigned>(p[0]) | (static_cast<unsigned>(p[1]) << 8U);
}

unsigned long u32(const std::uint8_t* p) {
  return static_cast<unsigned long>(p[0]) | (static_cast<unsigned long>(p[1]) << 8U) |
         (static_cast<unsigned long>(p[2]) << 16U) | (static_cast<unsigned long>(p[3]) << 24U);
}

const std::uint8_t* block(const std::uint8_t* payload, int b) {
  return payload + static_cast<std::ptrdiff_t>(b) * kBytesPerBlock;
}

int block_azimuth(const std::uint8_t* payload, int b) {
  return static_cast<int>(u16(block(payload, b) + 2));
}

const std::uint8_t* record(const std::uint8_t* payload, int b, int k) {
  return block(payload, b) + 4 + 3 * k;
}

bool is_vlp16_table(const double* elevation_deg) {
  for (int i = 0; i < 16; ++i) {
    if (elevation_deg[i] != kReferenceVlp16Elevation[i]) {
      return false;
    }
  }
  return true;
}

double deg_to_rad(double deg) { return deg * kPi / 180.0; }

struct Geometry {
  double elevation_deg[16];
  double vertical_offset_m[16];
};

Geometry make_geometry(const double* elevation_deg) {
  Geometry g{};
  const bool vlp16 = is_vlp16_table(elevation_deg);
  for (int i = 0; i < 16; ++i) {
    g.elevation_deg[i] = elevation_deg[i];
    g.vertical_offset_m[i] = vlp16 ? kVlp16VerticalOffsetMm[i] / 1000.0
                                   : kFocalDistanceM * std::tan(-deg_to_rad(elevation_deg[i]));
  }
  return g;
}

ReferencePoint make_reference_point(const Geometry& g, int laser, unsigned distance_raw,
                                    int intensity, int azimuth_cdeg, int echo) {
  const double d = static_cast<double>(distance_raw) * kMetresPerUnit;
  const double el = deg_to_rad(g.elevation_deg[laser]);
  const double az = deg_to_rad(static_cast<double>(azimuth_cdeg) / 100.0);
  ReferencePoint p{};
  // REP-103: x forward, y left; Velodyne azimuth is clockwise from +x seen from above.
  p.x = d * std::cos(el) * std::cos(az);
  p.y = -d * std::cos(el) * std::sin(az);
  p.z = d * std::sin(el) + g.vertical_offset_m[laser];
  p.distance = d;
  p.azimuth_deg = static_cast<double>(azimuth_cdeg) / 100.0;
  p.elevation_deg = g.elevation_deg[laser];
  p.laser = laser;
  p.echo = echo;
  p.intensity = intensity;
  return p;
}

}  // namespace

std::vector<ReferencePoint> reference_decode(const std::uint8_t* payload, std::size_t size,
                                             const double* elevation_deg) {
  std::vector<ReferencePoint> points;
  if (payload == nullptr || size != kPayloadBytes) {
    return points;
  }
  for (int b = 0; b < kBlocks; ++b) {
    if (block(payload, b)[0] != kFlagByte0 || block(payload, b)[1] != kFlagByte1 ||
        block_azimuth(payload, b) >= kTurn) {
      return points;
    }
  }
  const unsigned mode = payload[kModeAt];
  if (mode != kModeStrongest && mode != kModeLast && mode != kModeDual) {
    return points;
  }
  if (u32(payload + kTimestampAt) >= kHourUs) {
    return points;
  }
  const bool dual = mode == kModeDual;
  // Dual mode: blocks 2g and 2g+1 share one azimuth, so the next distinct azimuth is two
  // blocks on. Single modes: every block is its own group.
  const int groups = dual ? kBlocks / 2 : kBlocks;
  const int blocks_per_group = dual ? 2 : 1;
  int azimuth[kBlocks] = {};
  for (int g = 0; g < groups; ++g) {
    azimuth[g] = block_azimuth(payload, blocks_per_group * g);
    if (dual && block_azimuth(payload, 2 * g + 1) != azimuth[g]) {
      return points;
    }
  }
  int step[kBlocks] = {};
  for (int g = 0; g + 1 < groups; ++g) {
    step[g] = ((azimuth[g + 1] - azimuth[g]) % kTurn + kTurn) % kTurn;
    if (step[g] > kMaxStepCdeg) {
      return points;
    }
  }
  step[groups - 1] = step[groups - 2];  // the last group has no successor

  const Geometry geometry = make_geometry(elevation_deg);
  points.reserve(384);
  for (int g = 0; g < groups; ++g) {
    const int even = blocks_per_group * g;
    for (int k = 0; k < kRecords; ++k) {
      // Firing time of record k in units of 2.304 us; a block lasts 48 of them and the
      // second sequence (k >= 16) starts at 24.
      const int slot = (k % 16) + 24 * (k / 16);
      const double advance = static_cast<double>(step[g]) * static_cast<double>(slot) / 48.0;
      const int az = (azimuth[g] + static_cast<int>(std::lround(advance))) % kTurn;
      const int laser = k % 16;
      const std::uint8_t* last = record(payload, even, k);
      const unsigned d_last = u16(last);
      const int i_last = last[2];
      if (!dual) {
        if (d_last != 0U) {
          points.push_back(make_reference_point(geometry, laser, d_last, i_last, az, 1));
        }
        continue;
      }
      const std::uint8_t* strongest = record(payload, even + 1, k);
      const unsigned d_strongest = u16(strongest);
      const int i_strongest = strongest[2];
      if (d_strongest == d_last) {
        // One echo that is both the strongest and the last: reported once.
        if (d_last != 0U) {
          points.push_back(make_reference_point(geometry, laser, d_last, i_strongest, az, 3));
        }
        continue;
      }
      if (d_strongest != 0U) {
        points.push_back(make_reference_point(geometry, laser, d_strongest, i_strongest, az, 1));
      }
      if (d_last != 0U) {
        points.push_back(make_reference_point(geometry, laser, d_last, i_last, az, 2));
      }
    }
  }
  return points;
}

}  // namespace lidarwx::test
