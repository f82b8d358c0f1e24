#include "support/pipeline_runner.hpp"

#include <gtest/gtest.h>

namespace lidarwx::test {
namespace {

void feed(SensorPipeline& pipeline, const std::uint8_t* data, std::size_t size,
          std::int64_t host_time, bool collect_points, RunOutput& out) {
  static PointBuffer<vlp16::kMaxReturnsPerPacket> points;
  points.clear();
  const DatagramOutcome o =
      pipeline.process_datagram(data, size, host_time, collect_points ? &points : nullptr);
  if (collect_points && o.decoded) {
    const std::uint32_t after = pipeline.open_frame_index();
    const std::uint32_t before =
        o.frames_completed > 0
            ? pipeline.completed_frame(static_cast<std::uint8_t>(o.frames_completed - 1)).info.index
            : after;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::uint32_t frame = i < o.first_point_of_next_frame ? before : after;
      if (out.frame_points.size() <= frame) {
        out.frame_points.resize(frame + 1);
      }
      out.frame_points[frame].push_back(points[i]);
    }
  }
  for (std::uint8_t i = 0; i < o.frames_completed; ++i) {
    out.frames.push_back(pipeline.completed_frame(i));
  }
}

// End of stream: flush() until it has nothing left (held packets first, then the open frame).
void drain(SensorPipeline& pipeline, RunOutput& out) {
  for (std::uint8_t n = pipeline.flush(); n > 0U; n = pipeline.flush()) {
    for (std::uint8_t i = 0; i < n; ++i) {
      out.frames.push_back(pipeline.completed_frame(i));
    }
  }
}

}  // namespace

RunOutput run_packets(SensorPipeline& pipeline, const std::vector<Packet>& packets,
                      bool collect_points, bool flush) {
  RunOutput out;
  for (const Packet& p : packets) {
    feed(pipeline, p.data(), p.size(), kNoHostTime, collect_points, out);
  }
  if (flush) {
    drain(pipeline, out);
  }
  return out;
}

void expect_same_moments(const RoiMoments& a, const RoiMoments& b) {
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.sum_range_mm, b.sum_range_mm);
  EXPECT_EQ(a.sum_phi_cdeg, b.sum_phi_cdeg);
  EXPECT_EQ(a.sum_theta_cdeg, b.sum_theta_cdeg);
  EXPECT_EQ(a.sum_intensity, b.sum_intensity);
  EXPECT_EQ(a.sum_intensity_sq, b.sum_intensity_sq);
  EXPECT_EQ(a.sum_x, b.sum_x);
  EXPECT_EQ(a.sum_y, b.sum_y);
  EXPECT_EQ(a.sum_z, b.sum_z);
  EXPECT_EQ(a.sum_xx, b.sum_xx);
  EXPECT_EQ(a.sum_yy, b.sum_yy);
  EXPECT_EQ(a.sum_zz, b.sum_zz);
  EXPECT_EQ(a.sum_xy, b.sum_xy);
  EXPECT_EQ(a.sum_xz, b.sum_xz);
  EXPECT_EQ(a.sum_yz, b.sum_yz);
}

std::string test_data_path(const std::string& name) {
  return std::string(LIDARWX_TEST_DATA_DIR) + "/" + name;
}

void feed_datagram(SensorPipeline& pipeline, const std::uint8_t* data, std::size_t size,
                   std::int64_t host_time, bool collect_points, RunOutput& out) {
  feed(pipeline, data, size, host_time, collect_points, out);
}

void drain_pipeline(SensorPipeline& pipeline, RunOutput& out) { drain(pipeline, out); }

}  // namespace lidarwx::test
