// Runs a recording through the device pipeline, as the cyclic task would, and hands
// frames (and optionally decoded points) to the caller.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/sensor_pipeline.hpp"

namespace lidarwx::cli {

struct RunCallbacks {
  std::function<void(const FrameResult&)> on_frame;
  /// When set, every decoded return is delivered with the index of its frame (slower).
  std::function<void(std::uint32_t frame_index, const Point&)> on_point;
};

struct RunSummary {
  DecodeCounters counters{};
  host::CaptureStats capture{};
  SensorModel sensor = SensorModel::unknown;
};

/// False with a one-line *error naming the file when it cannot be read or holds no
/// decodable VLP-16 data packet.
bool run_recording(const std::string& path, const host::CaptureOptions& capture,
                   const PipelineConfig& config, const RunCallbacks& callbacks,
                   RunSummary* summary, std::string* error);

/// "frames 13 (2 incomplete), data packets 1000, ..." for stderr.
std::string summary_line(const RunSummary& summary);

}  // namespace lidarwx::cli
