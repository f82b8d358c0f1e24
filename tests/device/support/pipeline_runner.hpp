// Runs packets or a recording file through a SensorPipeline and collects what it emits.
#pragma once

#include <string>
#include <vector>

#include "lidarwx/sensor_pipeline.hpp"
#include "support/packet_builder.hpp"

namespace lidarwx::test {

struct RunOutput {
  std::vector<FrameResult> frames;
  /// With collect_points: every decoded point, grouped by frame index.
  std::vector<std::vector<Point>> frame_points;
};

RunOutput run_packets(SensorPipeline& pipeline, const std::vector<Packet>& packets,
                      bool collect_points = false, bool flush = true);

/// Reads a recording from tests/data (name relative to it) and runs it; fails the
/// current test (ADD_FAILURE) if the file cannot be read.
RunOutput run_recording(SensorPipeline& pipeline, const std::string& name,
                        bool collect_points = false);

/// Adds a test failure for every moment that differs (exact comparison).
void expect_same_moments(const RoiMoments& a, const RoiMoments& b);

/// Absolute path of a file in tests/data.
std::string test_data_path(const std::string& name);

}  // namespace lidarwx::test
