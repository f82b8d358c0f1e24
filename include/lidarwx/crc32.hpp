// CRC-32 as in IEEE 802.3 (and zlib, PNG): reflected polynomial 0xEDB88320, initial value
// and final XOR 0xFFFFFFFF. Check value: crc32("123456789") = 0xCBF43926.
//
// Table-driven with a 1 KiB constexpr table (flash on the device). No heap, no state but
// the caller's. Time: O(size), one table look-up per byte.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lidarwx {

/// Incremental CRC-32: Crc32 c; c.update(a, n); c.update(b, m); c.value().
class Crc32 {
 public:
  static constexpr std::uint32_t kInit = 0xFFFFFFFFU;
  static constexpr std::uint32_t kXorOut = 0xFFFFFFFFU;

  /// Feeds `size` bytes (data may be null only when size is 0).
  void update(const std::uint8_t* data, std::size_t size);
  /// CRC of all bytes fed so far; does not change the state.
  std::uint32_t value() const { return state_ ^ kXorOut; }
  void reset() { state_ = kInit; }

 private:
  std::uint32_t state_ = kInit;
};

/// One-shot CRC-32 of `size` bytes.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

}  // namespace lidarwx
