// The example images' stand-in for an Ethernet driver: a plausible strongest-return VLP-16
// packet at 600 rpm, 12 blocks ~40 cdeg apart, every return 5 m away, so frames really
// close at the cut azimuth.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::m7_example {

/// Time and azimuth advance of one packet (12 x 110.6 us, 12 x 40 cdeg).
inline constexpr std::uint32_t kPacketPeriodUs = 1327U;
inline constexpr std::uint32_t kPacketAzimuthStepCdeg = 12U * 40U;

inline void synthesise(std::uint8_t* packet, std::uint16_t azimuth_cdeg,
                       std::uint32_t timestamp_us) {
  for (std::size_t b = 0; b < vlp16::kBlocksPerPacket; ++b) {
    std::uint8_t* block = packet + b * vlp16::kBlockSize;
    vlp16::write_u16(block, vlp16::kBlockFlag);
    vlp16::write_u16(block + 2, static_cast<std::uint16_t>((azimuth_cdeg + b * 40U) % 36000U));
    for (std::size_t r = 0; r < vlp16::kRecordsPerBlock; ++r) {
      std::uint8_t* record = block + 4 + r * vlp16::kRecordSize;
      vlp16::write_u16(record, 2500U);  // 2 mm units
      record[2] = 10U;                  // reflectivity
    }
  }
  vlp16::write_u32(packet + vlp16::kTimestampOffset, timestamp_us);
  packet[vlp16::kReturnModeOffset] = static_cast<std::uint8_t>(vlp16::ReturnMode::strongest);
  packet[vlp16::kProductOffset] = static_cast<std::uint8_t>(vlp16::ProductId::vlp16);
}

}  // namespace lidarwx::m7_example
