#include "lidarwx/sim/packet_writer.hpp"

#include <cmath>

#include "lidarwx/vlp16_encoder.hpp"

namespace lidarwx::sim {

// Both round half up; inputs are never negative where it matters (clamped first).
std::uint16_t to_distance_raw(double range_m) {
  const double raw = range_m * 500.0 + 0.5;
  return raw < 1.0 ? std::uint16_t{1} : raw >= 65535.0 ? std::uint16_t{65535}
                                                       : static_cast<std::uint16_t>(raw);
}

std::uint8_t to_intensity_byte(double intensity) {
  const double v = intensity + 0.5;
  return v < 1.0 ? std::uint8_t{0} : v >= 255.0 ? std::uint8_t{255}
                                                : static_cast<std::uint8_t>(v);
}

namespace {

// Strongest mode: the echo of largest received power, intensity / distance^2 (ties: the
// nearer); last mode: the farthest echo. No echo: a zero record.
vlp16::Echo pick_single(const vlp16::Echo* echoes, std::size_t n, vlp16::ReturnMode mode) {
  vlp16::Echo best{};
  for (std::size_t i = 0; i < n; ++i) {
    const vlp16::Echo& e = echoes[i];
    if (e.distance_raw == 0U) {
      continue;
    }
    if (best.distance_raw == 0U) {
      best = e;
      continue;
    }
    if (mode == vlp16::ReturnMode::last) {
      best = e.distance_raw > best.distance_raw ? e : best;
      continue;
    }
    const std::uint64_t pe = std::uint64_t{e.intensity} * best.distance_raw * best.distance_raw;
    const std::uint64_t pb = std::uint64_t{best.intensity} * e.distance_raw * e.distance_raw;
    if (pe > pb || (pe == pb && e.distance_raw < best.distance_raw)) {
      best = e;
    }
  }
  return best;
}

}  // namespace

PacketWriter::PacketWriter(vlp16::ReturnMode mode, std::uint8_t product, Sink sink)
    : mode_(mode), product_(product), sink_(std::move(sink)) {}

bool PacketWriter::add(const FiringGroup& group) {
  const bool dual = mode_ == vlp16::ReturnMode::dual;
  if (groups_in_packet_ == 0) {
    vlp16::init_data_packet(packet_.data(), mode_, product_, group.timestamp_us);
    packet_time_s_ = group.time_s;
  }
  const std::size_t g = groups_in_packet_;
  vlp16::set_group_azimuth(packet_.data(), mode_, g, group.azimuth_cdeg);
  for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
    const Firing& f = group.firings[k];
    if (f.count == 0) {
      continue;  // init_data_packet left the record zero: no return
    }
    std::array<vlp16::Echo, kMaxEchoesPerFiring> echoes;
    for (std::size_t e = 0; e < f.count; ++e) {
      echoes[e] = {to_distance_raw(f.echoes[e].range_m), to_intensity_byte(f.echoes[e].intensity)};
    }
    if (!dual) {
      vlp16::set_single_return(packet_.data(), g, k, pick_single(echoes.data(), f.count, mode_));
    } else if (f.count == 1) {
      vlp16::set_dual_pair(packet_.data(), g, k, echoes[0], echoes[0]);  // one echo: identical pair
    } else {
      vlp16::set_dual_from_echoes(packet_.data(), g, k, echoes.data(), f.count);
    }
  }
  ++groups_in_packet_;
  const std::size_t capacity = dual ? vlp16::kBlocksPerPacket / 2 : vlp16::kBlocksPerPacket;
  return groups_in_packet_ < capacity || emit();
}

bool PacketWriter::emit() {
  groups_in_packet_ = 0;
  ++packets_;
  return sink_(packet_.data(), packet_.size(), packet_time_s_);
}

std::size_t PacketWriter::finish() {
  const std::size_t dropped = groups_in_packet_;
  groups_in_packet_ = 0;
  return dropped;
}

}  // namespace lidarwx::sim
