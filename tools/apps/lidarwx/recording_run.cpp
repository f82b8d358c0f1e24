#include "recording_run.hpp"

#include <sstream>

#include "lidarwx/linux/sensor_probe.hpp"

namespace lidarwx::cli {
bool run_recording(const std::string& path, const host::CaptureOptions& capture,
                   const PipelineConfig& requested, const RunCallbacks& callbacks,
                   RunSummary* summary, std::string* error) {
  auto reader = host::CaptureReader::open(path, capture, error);
  if (!reader) {
    return false;
  }
  PipelineConfig config = requested;
  if (config.sensor == SensorModel::unknown) {
    // The device detects the model from the live stream and skips the packets it needs to
    // decide; a host with the whole file looks ahead instead, so no packet is lost.
    const SensorModel ahead = host::detect_sensor_model(path, capture);
    if (laser_geometry(ahead) != nullptr) {
      config.sensor = ahead;
    }
  }
  static SensorPipeline pipeline;  // static: it is large-ish and must not live on the stack
  if (pipeline.configure(config) != Status::ok) {
    *error = "invalid pipeline configuration";
    return false;
  }
  PointBuffer<vlp16::kMaxReturnsPerPacket> points;
  host::Datagram d;
  auto emit = [&](std::uint8_t count) {
    for (std::uint8_t i = 0; i < count; ++i) {
      if (callbacks.on_frame) {
        callbacks.on_frame(pipeline.completed_frame(i));
      }
    }
  };
  while (reader->next(&d)) {
    points.clear();
    const DatagramOutcome outcome = pipeline.process_datagram(
        d.data, d.size, d.host_time_us, callbacks.on_point ? &points : nullptr);
    if (callbacks.on_point && outcome.decoded) {
      const std::uint32_t after = pipeline.open_frame_index();
      const std::uint32_t before =
          outcome.frames_completed > 0
              ? pipeline.completed_frame(static_cast<std::uint8_t>(outcome.frames_completed - 1))
                    .info.index
              : after;
      for (std::size_t i = 0; i < points.size(); ++i) {
        callbacks.on_point(i < outcome.first_point_of_next_frame ? before : after, points[i]);
      }
    }
    emit(outcome.frames_completed);
  }
  if (!reader->error().empty()) {
    *error = path + ": " + reader->error();
    return false;
  }
  emit(pipeline.flush());
  summary->counters = pipeline.counters();
  summary->capture = reader->stats();
  summary->sensor = pipeline.sensor();
  const DecodeCounters& c = summary->counters;
  if (c.data_packets == 0) {
    std::ostringstream why;
    if (c.unsupported_sensor > 0) {
      why << path << ": the sensor is not a VLP-16 or Puck (detected " << to_string(summary->sensor)
          << "); only the VLP-16 family is decoded";
    } else {
      why << path << ": no VLP-16 data packets (1206-byte UDP payloads to port "
          << capture.data_port << ")";
      if (malformed_datagrams(c) > 0) {
        why << "; " << malformed_datagrams(c) << " malformed datagrams rejected";
      }
      for (const auto& [port, count] : summary->capture.data_sized_on_other_ports) {
        why << "; " << count << " on port " << port << " (try --port " << port << ")";
        break;
      }
    }
    *error = why.str();
    return false;
  }
  return true;
}

std::string summary_line(const RunSummary& s) {
  const DecodeCounters& c = s.counters;
  std::ostringstream out;
  out << "sensor " << to_string(s.sensor) << ", frames " << c.frames << " (" << c.incomplete_frames
      << " incomplete), data packets " << c.data_packets << ", position packets "
      << c.position_packets << ", missing packets " << c.missing_packets;
  out << ", malformed " << malformed_datagrams(c) << ", skipped "
      << (c.timestamp_regressions + c.awaiting_detection + c.unsupported_sensor);
  return out.str();
}

}  // namespace lidarwx::cli
