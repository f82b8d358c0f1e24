// Validation and traversal of VLP-16 data packets.
//
// check_data_packet() validates a whole packet before anything is produced, so a bad
// packet never has a partial effect. walk_returns() then visits its returns in firing
// order with a compile-time visitor (no virtual call, no allocation). The dual-return
// rule is documented in docs/dual-return.md.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lidarwx/decode_counter_list.h"
#include "lidarwx/fixed_point.hpp"
#include "lidarwx/point.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/trig_table.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::vlp16 {

/// Outcome of checking one datagram. Everything but `ok` is counted and the packet skipped.
/// ok, or why a datagram is refused: the CHECK entries of decode_counter_list.h, in order
/// (each is counted in the DecodeCounters field of the same name).
enum class [[nodiscard]] PacketCheck : std::uint8_t{
    ok = 0,
#define LIDARWX_IGNORE(name)
#define LIDARWX_CHECK_ENUMERATOR(name, text) name,
    LIDARWX_DECODE_COUNTERS(LIDARWX_IGNORE, LIDARWX_CHECK_ENUMERATOR)
#undef LIDARWX_CHECK_ENUMERATOR
#undef LIDARWX_IGNORE
};

const char* to_string(PacketCheck check);

/// How the return mode of a packet is chosen.
enum class ReturnModeSetting : std::uint8_t {
  from_packet = 0,  ///< trust the factory byte; unknown bytes are rejected
  strongest,
  last,
  dual,
};

/// The mode a setting forces (mode set, true); false for from_packet (mode untouched).
constexpr bool forced_return_mode(ReturnModeSetting setting, ReturnMode& mode) {
  switch (setting) {
    case ReturnModeSetting::strongest: mode = ReturnMode::strongest; return true;
    case ReturnModeSetting::last: mode = ReturnMode::last; return true;
    case ReturnModeSetting::dual: mode = ReturnMode::dual; return true;
    case ReturnModeSetting::from_packet: return false;
  }
  return false;
}

/// Azimuth groups of a checked packet: 12 blocks in single modes, 6 block pairs in dual mode.
struct PacketLayout {
  ReturnMode mode;
  std::uint8_t groups;
  std::uint32_t timestamp_us;
  std::uint16_t azimuth[kBlocksPerPacket];
  /// Azimuth step to the next distinct azimuth (the last group reuses the previous step).
  std::uint16_t step[kBlocksPerPacket];
};

/// Checks a 512-byte datagram that claims to be a position (telemetry) packet, cheaply:
/// its timestamp (offset 198) below one hour, its PPS status byte (202) 0..3, and its NMEA
/// field (206) either empty (NUL: no GPS attached) or starting with '$'. Other offsets are
/// reserved or firmware-dependent and not checked (docs/frame-assembly.md).
/// Time: O(1). Returns ok or bad_position_packet (wrong_size for another size or null).
PacketCheck check_position_packet(const std::uint8_t* payload, std::size_t size);

/// Checks a datagram that claims to be a data packet.
/// Time: O(blocks). Memory: writes *layout only.
PacketCheck check_data_packet(const std::uint8_t* payload, std::size_t size,
                              ReturnModeSetting setting, std::uint16_t max_step_cdeg,
                              PacketLayout& layout);

/// Firing slot of record k within its block, in units of 2.304 us:
/// (k mod 16) + 24 * (k div 16); the second sequence starts at 24 * 2.304 = 55.296 us.
constexpr std::uint32_t firing_slot(std::uint32_t record) {
  return (record & 15U) + 24U * (record >> 4U);
}

/// Azimuth of record k: az + round(step * slot / 48) (the block spans 48 slots), wrapped
/// after rounding. Integer only, so identical on every target.
constexpr std::uint16_t interpolate_azimuth(std::uint16_t azimuth, std::uint16_t step,
                                            std::uint32_t record) {
  std::uint32_t a = azimuth + (2U * step * firing_slot(record) + 48U) / 96U;
  if (a >= kFullTurnCdeg) {
    a -= kFullTurnCdeg;
  }
  return static_cast<std::uint16_t>(a);
}

/// The fixed-point steps of make_point(), also used by the hot path's ROI test
/// (roi_return_test.hpp), so both compute the same millimetres by construction.
/// Horizontal range in units of 2 mm * 2^-15 (< 2^31).
inline std::int64_t horizontal_q(const LaserGeometry& geometry, std::uint32_t laser,
                                 std::uint16_t distance_raw) {
  return (std::int64_t{distance_raw} * geometry.cos_q30[laser]) >> 15U;
}
/// x (REP-103, forward) in mm: the horizontal range times a Q1.30 cosine (< 2^61), rounded once.
inline std::int32_t x_mm(std::int64_t horizontal, const SinCos& sc) {
  return static_cast<std::int32_t>(round_shift(horizontal * sc.cos_q30, 44U));
}
/// y (REP-103, left) in mm: Velodyne azimuths turn clockwise.
inline std::int32_t y_mm(std::int64_t horizontal, const SinCos& sc) {
  return static_cast<std::int32_t>(-round_shift(horizontal * sc.sin_q30, 44U));
}
/// z in mm, the laser's vertical offset included.
inline std::int32_t z_mm(const LaserGeometry& geometry, std::uint32_t laser,
                         std::uint32_t distance_raw) {
  return static_cast<std::int32_t>(round_shift(
      std::int64_t{distance_raw} * geometry.sin_q30[laser] + geometry.vertical_offset_q[laser],
      29U));
}

/// Cartesian point of one return, from the steps above.
inline Point make_point(const LaserGeometry& geometry, std::uint32_t laser,
                        std::uint16_t distance_raw, std::uint8_t intensity,
                        std::uint16_t azimuth_cdeg, std::uint8_t echo) {
  const SinCos sc = sin_cos_cdeg(azimuth_cdeg);
  const std::int64_t rho = horizontal_q(geometry, laser, distance_raw);
  Point p{};
  p.x_mm = x_mm(rho, sc);
  p.y_mm = y_mm(rho, sc);
  p.z_mm = z_mm(geometry, laser, distance_raw);
  p.distance_mm = 2U * std::uint32_t{distance_raw};
  p.azimuth_cdeg = azimuth_cdeg;
  p.elevation_cdeg = geometry.elevation_cdeg[laser];
  p.laser = static_cast<std::uint8_t>(laser);
  p.echo = echo;
  p.intensity = intensity;
  return p;
}

/// Visits the returns of a packet that passed check_data_packet(), in firing order.
///
/// Visitor interface (all calls inline):
///   void begin_group(std::uint16_t azimuth, std::uint16_t step);   // per block / pair
///   void begin_sequence(std::uint16_t azimuth);                    // per firing sequence
///   void on_return(std::uint32_t record, std::uint16_t distance_raw,
///                  std::uint8_t intensity, std::uint8_t echo);     // record = 0..31
///
/// Dual mode: even block = last return (echo 2), odd block = strongest or second strongest
/// (echo 1). Equal distances mean one echo that is both: reported once as kEchoBoth with the
/// odd block's intensity. Zero distances are never reported.
/// Time: O(384) records. Memory: none.
template <class Visitor>
void walk_returns(const std::uint8_t* payload, const PacketLayout& layout, Visitor& visitor) {
  const bool dual = layout.mode == ReturnMode::dual;
  for (std::uint32_t g = 0; g < layout.groups; ++g) {
    const std::uint16_t az = layout.azimuth[g];
    const std::uint16_t step = layout.step[g];
    visitor.begin_group(az, step);
    const std::size_t first_block = dual ? 2U * g : g;
    for (std::uint32_t seq = 0; seq < 2U; ++seq) {
      visitor.begin_sequence(interpolate_azimuth(az, step, 16U * seq));
      for (std::uint32_t k = 16U * seq; k < 16U * seq + 16U; ++k) {
        const std::uint8_t* rec = record_at(payload, first_block, k);
        const std::uint16_t d = read_u16(rec);
        if (!dual) {
          if (d != 0U) {
            visitor.on_return(k, d, rec[2], kEcho1);
          }
          continue;
        }
        const std::uint8_t* strongest = rec + kBlockSize;
        const std::uint16_t ds = read_u16(strongest);
        if (ds == d) {
          if (d != 0U) {
            visitor.on_return(k, d, strongest[2], kEchoBoth);
          }
          continue;
        }
        if (ds != 0U) {
          visitor.on_return(k, ds, strongest[2], kEcho1);
        }
        if (d != 0U) {
          visitor.on_return(k, d, rec[2], kEcho2);
        }
      }
    }
  }
}

}  // namespace lidarwx::vlp16
