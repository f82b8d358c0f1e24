// Writes VLP-16 data packets: used by tests, benchmarks and the weather simulator, so
// that everything we emit decodes through the same rules we read with.
// Dual-return block rules: docs/dual-return.md. Time: O(1) per call; no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::vlp16 {

/// One echo of a beam: raw distance in 2 mm units (0 = none) and reflectivity.
struct Echo {
  std::uint16_t distance_raw = 0;
  std::uint8_t intensity = 0;
};

/// Clears a 1206-byte buffer into a packet with valid block flags, zero records, the
/// timestamp and both factory bytes.
void init_data_packet(std::uint8_t* packet, ReturnMode mode, std::uint8_t product,
                      std::uint32_t timestamp_us);

/// Azimuth of a group: block `group` in single modes; both blocks 2g and 2g+1 in dual mode.
void set_group_azimuth(std::uint8_t* packet, ReturnMode mode, std::size_t group,
                       std::uint16_t azimuth_cdeg);

/// Single modes: record 0..31 of block 0..11.
void set_single_return(std::uint8_t* packet, std::size_t block, std::size_t record, Echo echo);

/// Dual mode, low level: writes `last` to the even block and `strongest` (already the
/// second strongest where the manual says so) to the odd block of pair `group`.
void set_dual_pair(std::uint8_t* packet, std::size_t group, std::size_t record, Echo strongest,
                   Echo last);

/// Dual mode, from all echoes of one beam (any order, zero distances ignored): last = the
/// farthest echo; odd block = the strongest, or the second strongest if the strongest is
/// also the last; a single echo fills both blocks identically. "Strongest" is by received
/// power, intensity / distance^2 (the intensity byte is range-calibrated reflectivity);
/// ties go to the nearer echo. At most `count` <= 8 echoes are read.
void set_dual_from_echoes(std::uint8_t* packet, std::size_t group, std::size_t record,
                          const Echo* echoes, std::size_t count);

}  // namespace lidarwx::vlp16
