// Encodes firing groups into VLP-16 data packets in a chosen return mode with the
// library's encoder (docs/dual-return.md): dual = last return in the even block, the
// strongest (or second strongest) in the odd block; strongest = the echo of largest
// received power (intensity / range^2); last = the farthest echo.
#pragma once

#include <array>
#include <cstdint>
#include <functional>

#include "lidarwx/sim/firing.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::sim {

class PacketWriter {
 public:
  using Sink = std::function<bool(const std::uint8_t* payload, std::size_t size, double time_s)>;

  PacketWriter(vlp16::ReturnMode mode, std::uint8_t product, Sink sink);

  /// Adds one group; a full packet (12 groups single, 6 dual) goes to the sink.
  bool add(const FiringGroup& group);
  /// Ends the stream. Groups that do not fill a whole packet are dropped (a sensor never
  /// sends a partial packet); returns how many.
  std::size_t finish();

  std::uint64_t packets() const { return packets_; }

 private:
  bool emit();

  vlp16::ReturnMode mode_;
  std::uint8_t product_;
  Sink sink_;
  std::array<std::uint8_t, vlp16::kDataPacketSize> packet_{};
  std::size_t groups_in_packet_ = 0;
  double packet_time_s_ = 0.0;
  std::uint64_t packets_ = 0;
};

/// Raw distance (2 mm units, 1..65535) and intensity byte (0..255) of an echo.
std::uint16_t to_distance_raw(double range_m);
std::uint8_t to_intensity_byte(double intensity);

}  // namespace lidarwx::sim
