// A classic CAN data frame as the device library produces it, independent of any driver.
// The platform layer maps it onto its controller (struct can_frame on Linux SocketCAN).
#pragma once

#include <array>
#include <cstdint>

namespace lidarwx {

inline constexpr std::uint32_t kCanStandardIdMask = 0x7FFU;
inline constexpr std::uint32_t kCanExtendedIdMask = 0x1FFFFFFFU;

struct CanFrame {
  std::uint32_t id = 0;   ///< 11-bit (or 29-bit when extended) identifier, no flag bits
  bool extended = false;  ///< 29-bit identifier
  std::uint8_t dlc = 0;   ///< 0..8 data bytes
  std::array<std::uint8_t, 8> data{};
};

}  // namespace lidarwx
