#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx::vlp16 {
PacketCheck check_position_packet(const std::uint8_t* payload, std::size_t size) {
  if (payload == nullptr || size != kPositionPacketSize) {
    return PacketCheck::wrong_size;
  }
  const std::uint8_t nmea = payload[kPositionNmeaOffset];
  if (read_u32(payload + kPositionTimestampOffset) >= kMicrosecondsPerHour ||
      payload[kPositionPpsOffset] > kPositionPpsMax || (nmea != 0U && nmea != '$')) {
    return PacketCheck::bad_position_packet;
  }
  return PacketCheck::ok;
}

PacketCheck check_data_packet(const std::uint8_t* payload, std::size_t size,
                              ReturnModeSetting setting, std::uint16_t max_step_cdeg,
                              PacketLayout& layout) {
  if (payload == nullptr || size != kDataPacketSize) {
    return PacketCheck::wrong_size;
  }
  for (std::size_t b = 0; b < kBlocksPerPacket; ++b) {
    if (block_flag(payload, b) != kBlockFlag) {
      return PacketCheck::bad_block_flag;
    }
    if (block_azimuth(payload, b) >= kFullTurnCdeg) {
      return PacketCheck::bad_azimuth;
    }
  }
  const std::uint8_t mode_byte = payload[kReturnModeOffset];
  ReturnMode mode = ReturnMode::strongest;
  if (forced_return_mode(setting, mode)) {
    // A configured mode decodes packets whose byte is unset or garbage (old firmware), but
    // never packets that clearly announce another mode.
    if (is_known_return_mode(mode_byte) && static_cast<ReturnMode>(mode_byte) != mode) {
      return PacketCheck::return_mode_mismatch;
    }
  } else if (is_known_return_mode(mode_byte)) {
    mode = static_cast<ReturnMode>(mode_byte);
  } else {
    return PacketCheck::unknown_return_mode;
  }
  const std::uint32_t timestamp = packet_timestamp_us(payload);
  if (timestamp >= kMicrosecondsPerHour) {
    return PacketCheck::bad_timestamp;
  }

  PacketLayout out{};
  out.mode = mode;
  out.timestamp_us = timestamp;
  const bool dual = mode == ReturnMode::dual;
  out.groups = static_cast<std::uint8_t>(dual ? kBlocksPerPacket / 2 : kBlocksPerPacket);
  for (std::size_t g = 0; g < out.groups; ++g) {
    const std::size_t block = dual ? 2 * g : g;
    out.azimuth[g] = block_azimuth(payload, block);
    if (dual && block_azimuth(payload, block + 1) != out.azimuth[g]) {
      return PacketCheck::dual_pair_mismatch;
    }
  }
  for (std::size_t g = 0; g + 1 < out.groups; ++g) {
    const std::uint32_t step =
        (out.azimuth[g + 1] + kFullTurnCdeg - out.azimuth[g]) % kFullTurnCdeg;
    if (step > max_step_cdeg) {
      return PacketCheck::non_monotonic_azimuth;
    }
    out.step[g] = static_cast<std::uint16_t>(step);
  }
  out.step[out.groups - 1] = out.step[out.groups - 2];
  layout = out;
  return PacketCheck::ok;
}

}  // namespace lidarwx::vlp16
