#include "lidarwx/linux/sensor_probe.hpp"

#include "lidarwx/sensor_detector.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx::host {

SensorModel detect_sensor_model(const std::string& path, const CaptureOptions& capture) {
  std::string ignored;
  auto reader = CaptureReader::open(path, capture, &ignored);
  if (!reader) {
    return SensorModel::unknown;
  }
  SensorDetector detector;
  Datagram d;
  for (int seen = 0; seen < 200 && reader->next(&d); ++seen) {
    vlp16::PacketLayout layout{};
    // The widest step the pipeline accepts, so that any valid configuration agrees.
    if (vlp16::check_data_packet(d.data, d.size, vlp16::ReturnModeSetting::from_packet, 300,
                                 layout) != vlp16::PacketCheck::ok) {
      continue;
    }
    const SensorModel m =
        detector.observe(d.data[vlp16::kProductOffset], layout.timestamp_us, layout.groups);
    if (m != SensorModel::unknown) {
      return m;
    }
  }
  return SensorModel::unknown;
}

}  // namespace lidarwx::host
