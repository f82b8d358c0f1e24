// Synthetic VLP-16 packet streams for tests: a sensor rotating at a given rate, with
// records filled by a callback. Built with the library's encoder.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "lidarwx/vlp16_encoder.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::test {

using Packet = std::array<std::uint8_t, vlp16::kDataPacketSize>;

struct StreamSpec {
  vlp16::ReturnMode mode = vlp16::ReturnMode::strongest;
  std::uint8_t product = static_cast<std::uint8_t>(vlp16::ProductId::vlp16);
  double rpm = 600.0;
  std::uint32_t start_timestamp_us = 1000;
  double start_azimuth_cdeg = 0.0;
};

/// Writes the records of one azimuth group (block in single modes, block pair in dual).
using GroupFiller =
    std::function<void(Packet& packet, std::size_t group, std::uint16_t group_azimuth_cdeg)>;

class PacketStream {
 public:
  explicit PacketStream(const StreamSpec& spec);
  /// The next packet in time; azimuths advance with the rotation rate, wrapping at 360.
  Packet next(const GroupFiller& fill);
  /// Skips n packets (as if lost) without producing them.
  void skip(std::size_t n);
  std::size_t groups_per_packet() const;
  /// Azimuth advance per group, cdeg.
  double step_cdeg() const { return step_cdeg_; }

 private:
  StreamSpec spec_;
  double azimuth_cdeg_;
  double timestamp_ns_;
  double step_cdeg_;
};

/// Fills every record of a group with the same echoes (single modes use `strongest`).
GroupFiller uniform_filler(vlp16::ReturnMode mode, vlp16::Echo strongest, vlp16::Echo last);

/// n packets of one stream.
std::vector<Packet> make_stream(const StreamSpec& spec, std::size_t packets,
                                const GroupFiller& fill);

}  // namespace lidarwx::test
