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
/// current test (ADD_FAILURE) if the file cannot be read. Host test support only
/// (tests/platform/recording_runner.cpp: the capture reader, libpcap).
RunOutput run_recording(SensorPipeline& pipeline, const std::string& name,
                        bool collect_points = false);

/// One datagram with its arrival time into the pipeline, and the end of the stream: the
/// steps of run_packets, for runners of other sources (run_recording).
void feed_datagram(SensorPipeline& pipeline, const std::uint8_t* data, std::size_t size,
                   std::int64_t host_time, bool collect_points, RunOutput& out);
void drain_pipeline(SensorPipeline& pipeline, RunOutput& out);

/// Adds a test failure for every moment that differs (exact comparison).
void expect_same_moments(const RoiMoments& a, const RoiMoments& b);

/// Absolute path of a file in tests/data.
std::string test_data_path(const std::string& name);

}  // namespace lidarwx::test
