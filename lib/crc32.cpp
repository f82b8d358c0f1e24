#include "lidarwx/crc32.hpp"

#include <array>

namespace lidarwx {
namespace {

constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256U; ++i) {
    std::uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) {
      c = (c & 1U) != 0U ? (c >> 1) ^ 0xEDB88320U : c >> 1;
    }
    table[i] = c;
  }
  return table;
}

constexpr std::array<std::uint32_t, 256> kTable = make_table();
static_assert(kTable[1] == 0x77073096U, "CRC-32 table");
static_assert(kTable[255] == 0x2D02EF8DU, "CRC-32 table");

}  // namespace

void Crc32::update(const std::uint8_t* data, std::size_t size) {
  std::uint32_t c = state_;
  for (std::size_t i = 0; i < size; ++i) {
    c = kTable[(c ^ data[i]) & 0xFFU] ^ (c >> 8);
  }
  state_ = c;
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  Crc32 c;
  c.update(data, size);
  return c.value();
}

}  // namespace lidarwx
