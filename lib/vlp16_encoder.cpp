#include "lidarwx/vlp16_encoder.hpp"

namespace lidarwx::vlp16 {
namespace {

void write_record(std::uint8_t* packet, std::size_t block, std::size_t record, Echo echo) {
  std::uint8_t* rec = packet + block * kBlockSize + 4 + record * kRecordSize;
  write_u16(rec, echo.distance_raw);
  rec[2] = echo.distance_raw == 0U ? std::uint8_t{0} : echo.intensity;
}

// True when a is the stronger echo. The sensor ranks echoes by received power; the
// intensity byte is reflectivity calibrated for range, so power ~ intensity / distance^2.
// Compared exactly in integers: a.i * b.d^2 vs b.i * a.d^2 (< 2^8 * 2^32 = 2^40).
// Ties go to the nearer echo, so the choice is deterministic.
bool stronger(const Echo& a, const Echo& b) {
  const std::uint64_t pa = std::uint64_t{a.intensity} * b.distance_raw * b.distance_raw;
  const std::uint64_t pb = std::uint64_t{b.intensity} * a.distance_raw * a.distance_raw;
  return pa > pb || (pa == pb && a.distance_raw < b.distance_raw);
}

}  // namespace

void init_data_packet(std::uint8_t* packet, ReturnMode mode, std::uint8_t product,
                      std::uint32_t timestamp_us) {
  for (std::size_t i = 0; i < kDataPacketSize; ++i) {
    packet[i] = 0;
  }
  for (std::size_t b = 0; b < kBlocksPerPacket; ++b) {
    write_u16(packet + b * kBlockSize, kBlockFlag);
  }
  write_u32(packet + kTimestampOffset, timestamp_us);
  packet[kReturnModeOffset] = static_cast<std::uint8_t>(mode);
  packet[kProductOffset] = product;
}

void set_group_azimuth(std::uint8_t* packet, ReturnMode mode, std::size_t group,
                       std::uint16_t azimuth_cdeg) {
  if (mode == ReturnMode::dual) {
    write_u16(packet + (2 * group) * kBlockSize + 2, azimuth_cdeg);
    write_u16(packet + (2 * group + 1) * kBlockSize + 2, azimuth_cdeg);
  } else {
    write_u16(packet + group * kBlockSize + 2, azimuth_cdeg);
  }
}

void set_single_return(std::uint8_t* packet, std::size_t block, std::size_t record, Echo echo) {
  write_record(packet, block, record, echo);
}

void set_dual_pair(std::uint8_t* packet, std::size_t group, std::size_t record, Echo strongest,
                   Echo last) {
  write_record(packet, 2 * group, record, last);
  write_record(packet, 2 * group + 1, record, strongest);
}

void set_dual_from_echoes(std::uint8_t* packet, std::size_t group, std::size_t record,
                          const Echo* echoes, std::size_t count) {
  constexpr std::size_t kMaxEchoes = 8;
  const std::size_t n = count < kMaxEchoes ? count : kMaxEchoes;
  const Echo* last = nullptr;
  const Echo* strongest = nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    const Echo& e = echoes[i];
    if (e.distance_raw == 0U) {
      continue;
    }
    if (last == nullptr || e.distance_raw > last->distance_raw) {
      last = &e;
    }
    if (strongest == nullptr || stronger(e, *strongest)) {
      strongest = &e;
    }
  }
  if (last == nullptr) {
    set_dual_pair(packet, group, record, Echo{}, Echo{});
    return;
  }
  if (strongest == last) {
    const Echo* second = nullptr;
    for (std::size_t i = 0; i < n; ++i) {
      const Echo& e = echoes[i];
      if (e.distance_raw == 0U || &e == last || e.distance_raw == last->distance_raw) {
        continue;
      }
      if (second == nullptr || stronger(e, *second)) {
        second = &e;
      }
    }
    strongest = second != nullptr ? second : last;
  }
  // strongest is set in the same iteration as last, and last is not null here.
  // cppcheck-suppress nullPointer
  set_dual_pair(packet, group, record, *strongest, *last);
}

}  // namespace lidarwx::vlp16
