// Layout of the Velodyne VLP-16 / Puck data packet (UDP payload, 1206 bytes) and
// the position packet (512 bytes). Source: VLP-16 user manual 63-9243 rev D chapter 9
// (section 9.3), cross-checked against the open decoders ros-drivers/velodyne and
// valgur/velodyne_decoder. All multi-byte fields are little-endian.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lidarwx::vlp16 {

inline constexpr std::size_t kDataPacketSize = 1206;
inline constexpr std::size_t kPositionPacketSize = 512;
inline constexpr std::size_t kBlocksPerPacket = 12;
inline constexpr std::size_t kBlockSize = 100;
inline constexpr std::size_t kRecordsPerBlock = 32;  // two firing sequences of 16 lasers
inline constexpr std::size_t kRecordSize = 3;
inline constexpr std::size_t kLasers = 16;
inline constexpr std::size_t kMaxReturnsPerPacket = kBlocksPerPacket * kRecordsPerBlock;  // 384
inline constexpr std::uint16_t kBlockFlag = 0xEEFF;  // bytes FF EE on the wire
inline constexpr std::size_t kTimestampOffset = 1200;
inline constexpr std::size_t kReturnModeOffset = 1204;
inline constexpr std::size_t kProductOffset = 1205;
inline constexpr std::uint32_t kMicrosecondsPerHour = 3600000000U;

/// Nanoseconds between the starts of two firing sequences (55.296 us), and per block.
inline constexpr std::uint32_t kSequenceNs = 55296;
inline constexpr std::uint32_t kBlockNs = 2 * kSequenceNs;

/// Factory byte 1 (offset 1204).
enum class ReturnMode : std::uint8_t {
  strongest = 0x37,
  last = 0x38,
  dual = 0x39,
};

/// Factory byte 2 (offset 1205). 0x21 is also sent by early VLP-16 firmware.
enum class ProductId : std::uint8_t {
  hdl32e = 0x21,
  vlp16 = 0x22,
  vlp32ab = 0x23,
  puck_hires = 0x24,
  vlp32c = 0x28,
};

/// Position packet (payload offsets: VLP-16 manual section 9.3.3, tables 9-3 and 9-4, less
/// the 42-byte frame header; valgur/velodyne_decoder reads the same offsets).
inline constexpr std::size_t kPositionTimestampOffset = 198;
inline constexpr std::size_t kPositionPpsOffset = 202;
inline constexpr std::size_t kPositionNmeaOffset = 206;
inline constexpr std::uint8_t kPositionPpsMax = 3;  ///< 0 none, 1 synchronizing, 2 locked, 3 error

/// True for a product byte that names one of the sensors of ProductId (0x00 and 0xFF,
/// for example, name none: old firmware leaves the byte unset).
constexpr bool is_known_product(std::uint8_t byte) {
  switch (static_cast<ProductId>(byte)) {
    case ProductId::hdl32e:
    case ProductId::vlp16:
    case ProductId::vlp32ab:
    case ProductId::puck_hires:
    case ProductId::vlp32c: return true;
  }
  return false;
}

/// "strongest", "last" or "dual". Never null.
const char* to_string(ReturnMode mode);

constexpr bool is_known_return_mode(std::uint8_t byte) {
  return byte == static_cast<std::uint8_t>(ReturnMode::strongest) ||
         byte == static_cast<std::uint8_t>(ReturnMode::last) ||
         byte == static_cast<std::uint8_t>(ReturnMode::dual);
}

constexpr std::uint16_t read_u16(const std::uint8_t* bytes) {
  return static_cast<std::uint16_t>(bytes[0] | (bytes[1] << 8U));
}

constexpr std::uint32_t read_u32(const std::uint8_t* bytes) {
  return static_cast<std::uint32_t>(bytes[0]) | (static_cast<std::uint32_t>(bytes[1]) << 8U) |
         (static_cast<std::uint32_t>(bytes[2]) << 16U) |
         (static_cast<std::uint32_t>(bytes[3]) << 24U);
}

constexpr void write_u16(std::uint8_t* bytes, std::uint16_t value) {
  bytes[0] = static_cast<std::uint8_t>(value & 0xFFU);
  bytes[1] = static_cast<std::uint8_t>(value >> 8U);
}

constexpr void write_u32(std::uint8_t* bytes, std::uint32_t value) {
  for (unsigned i = 0; i < 4; ++i) {
    bytes[i] = static_cast<std::uint8_t>((value >> (8U * i)) & 0xFFU);
  }
}

constexpr const std::uint8_t* block_at(const std::uint8_t* payload, std::size_t block) {
  return payload + block * kBlockSize;
}

constexpr std::uint16_t block_flag(const std::uint8_t* payload, std::size_t block) {
  return read_u16(block_at(payload, block));
}

constexpr std::uint16_t block_azimuth(const std::uint8_t* payload, std::size_t block) {
  return read_u16(block_at(payload, block) + 2);
}

/// Record k (0..31) of a block: distance in 2 mm units (0 = no return) and reflectivity.
constexpr const std::uint8_t* record_at(const std::uint8_t* payload, std::size_t block,
                                        std::size_t record) {
  return block_at(payload, block) + 4 + record * kRecordSize;
}

constexpr std::uint32_t packet_timestamp_us(const std::uint8_t* payload) {
  return read_u32(payload + kTimestampOffset);
}

}  // namespace lidarwx::vlp16
