#include "lidarwx/sim/recording_source.hpp"

#include "lidarwx/linux/sensor_probe.hpp"
#include "lidarwx/time_resolution.hpp"

namespace lidarwx::sim {

bool RecordingSource::open(const std::string& path, const host::CaptureOptions& capture,
                           SensorModel sensor, std::string* error) {
  capture_ = capture;
  if (sensor == SensorModel::unknown) {
    sensor = host::detect_sensor_model(path, capture);
  }
  reader_ = host::CaptureReader::open(path, capture, error);
  if (!reader_) {
    return false;
  }
  if (sensor == SensorModel::hdl32e || sensor == SensorModel::unsupported) {
    *error = path + ": the sensor is not a VLP-16 or Puck (detected " +
             std::string(to_string(sensor)) + ")";
    return false;
  }
  geometry_ = sensor == SensorModel::puck_hires ? &kPuckHiResGeometry : &kVlp16Geometry;
  if (!load_packet()) {
    *error = reader_->error().empty()
                 ? path + ": no VLP-16 data packets (1206-byte UDP payloads to port " +
                       std::to_string(capture.data_port) + ")"
                 : path + ": " + reader_->error();
    return false;
  }
  return true;
}

bool RecordingSource::load_packet() {
  host::Datagram d;
  while (reader_->next(&d)) {
    vlp16::PacketLayout layout{};
    if (vlp16::check_data_packet(d.data, d.size, vlp16::ReturnModeSetting::from_packet, 300,
                                 layout) != vlp16::PacketCheck::ok) {
      if (d.size != vlp16::kPositionPacketSize) {
        ++packets_skipped_;
      }
      continue;
    }
    std::copy(d.data, d.data + d.size, packet_);
    layout_ = layout;
    mode_ = layout.mode;
    product_ = packet_[vlp16::kProductOffset];
    // Raw files carry no capture time: the stamp itself serves as the clock.
    const std::int64_t t = resolve_packet_time(layout.timestamp_us, d.host_time_us);
    packet_time_s_ = static_cast<double>(t) * 1e-6;
    next_group_ = 0;
    have_packet_ = true;
    ++packets_used_;
    return true;
  }
  have_packet_ = false;
  return false;
}

bool RecordingSource::next(FiringGroup& out) {
  if (!have_packet_ || (next_group_ >= layout_.groups && !load_packet())) {
    return false;
  }
  const std::uint32_t g = next_group_++;
  const bool dual = mode_ == vlp16::ReturnMode::dual;
  out.azimuth_cdeg = layout_.azimuth[g];
  out.step_cdeg = layout_.step[g];
  const double offset_s = static_cast<double>(g) * vlp16::kBlockNs * 1e-9;
  out.time_s = packet_time_s_ + offset_s;
  out.timestamp_us = static_cast<std::uint32_t>(
      (layout_.timestamp_us + static_cast<std::uint64_t>(g) * vlp16::kBlockNs / 1000U) %
      vlp16::kMicrosecondsPerHour);
  const std::size_t block = dual ? 2U * g : g;
  for (std::uint32_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
    Firing& f = out.firings[k];
    f.count = 0;  // the echo slots beyond count are never read: no need to clear them
    f.laser = static_cast<std::uint8_t>(k & 15U);
    f.elevation_deg = geometry_->elevation_cdeg[f.laser] / 100.0;
    f.azimuth_deg = vlp16::interpolate_azimuth(out.azimuth_cdeg, out.step_cdeg, k) / 100.0;
    const std::uint8_t* rec = vlp16::record_at(packet_, block, k);
    const std::uint16_t d = vlp16::read_u16(rec);
    if (d != 0U) {
      f.add({d * 0.002, static_cast<double>(rec[2]), EchoSource::target, false});
    }
    if (dual) {
      const std::uint8_t* strongest = rec + vlp16::kBlockSize;
      const std::uint16_t ds = vlp16::read_u16(strongest);
      if (ds != 0U && ds != d) {
        f.add({ds * 0.002, static_cast<double>(strongest[2]), EchoSource::target, false});
      }
    }
  }
  return true;
}

}  // namespace lidarwx::sim
