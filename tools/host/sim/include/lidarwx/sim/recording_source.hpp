// Firing groups from a recorded VLP-16 stream (pcap, pcapng or raw payloads, any return
// mode), decoded by the library's own packet checks. Dual-return beams give one or two
// echoes; an identical pair gives one.
#pragma once

#include <memory>
#include <string>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/sim/firing.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx::sim {

class RecordingSource {
 public:
  /// Opens the recording; false with a one-line *error naming the file when it cannot be
  /// read or holds no VLP-16 data. `sensor` unknown = detect from the stream.
  bool open(const std::string& path, const host::CaptureOptions& capture, SensorModel sensor,
            std::string* error);

  /// The next group in stream order; false at the end.
  bool next(FiringGroup& out);

  vlp16::ReturnMode input_mode() const { return mode_; }
  std::uint8_t product() const { return product_; }
  std::uint64_t packets_used() const { return packets_used_; }
  std::uint64_t packets_skipped() const { return packets_skipped_; }

 private:
  bool load_packet();

  std::unique_ptr<host::CaptureReader> reader_;
  host::CaptureOptions capture_{};
  const LaserGeometry* geometry_ = &kVlp16Geometry;
  vlp16::PacketLayout layout_{};
  vlp16::ReturnMode mode_ = vlp16::ReturnMode::strongest;
  std::uint8_t product_ = 0x22;
  std::uint8_t packet_[vlp16::kDataPacketSize] = {};
  double packet_time_s_ = 0.0;
  std::uint32_t next_group_ = 0;
  bool have_packet_ = false;
  std::uint64_t packets_used_ = 0;
  std::uint64_t packets_skipped_ = 0;
};


}  // namespace lidarwx::sim
