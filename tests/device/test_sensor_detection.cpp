#include <gtest/gtest.h>

#include "lidarwx/sensor_pipeline.hpp"
#include "support/packet_builder.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx {
namespace {

using test::StreamSpec;

std::vector<test::Packet> stream_with_product(std::uint8_t product, std::size_t n) {
  StreamSpec spec;
  spec.product = product;
  return test::make_stream(spec, n, test::uniform_filler(spec.mode, {2500, 40}, {}));
}

TEST(SensorDetection, ProductByteOfVlp16AndPuckHiResDecidesAtOnce) {
  SensorDetector d;
  EXPECT_EQ(d.observe(0x22, 0, 12), SensorModel::vlp16);
  SensorDetector h;
  EXPECT_EQ(h.observe(0x24, 0, 12), SensorModel::puck_hires);
  SensorDetector v32;
  EXPECT_EQ(v32.observe(0x28, 0, 12), SensorModel::unsupported);
}

TEST(SensorDetection, EarlyVlp16FirmwareSending0x21IsTimedAsVlp16) {
  SensorDetector d;
  std::uint32_t t = 5000;
  EXPECT_EQ(d.observe(0x21, t, 12), SensorModel::unknown);
  for (int i = 0; i < 2; ++i) {
    t += 1327;
    EXPECT_EQ(d.observe(0x21, t, 12), SensorModel::unknown);
  }
  t += 1327;
  EXPECT_EQ(d.observe(0x21, t, 12), SensorModel::vlp16);
}

TEST(SensorDetection, Hdl32eTimingIsRecognised) {
  SensorDetector d;
  std::uint32_t t = 3599999000U;  // across the hour wrap, too
  SensorModel m = SensorModel::unknown;
  for (int i = 0; i < 5; ++i) {
    m = d.observe(0x21, t, 12);
    t = (t + 553) % 3600000000U;
  }
  EXPECT_EQ(m, SensorModel::hdl32e);
}

TEST(SensorDetection, InconsistentTimingNeverDecides) {
  SensorDetector d;
  std::uint32_t t = 0;
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(d.observe(0x21, t, 12), SensorModel::unknown);
    t += (i % 2 == 0) ? 1327U : 553U;
  }
}

TEST(SensorDetection, RealHdl32eRecordingIsDetectedAndNotDecoded) {
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
  const test::RunOutput out = test::run_recording(pipeline, "rustlidar_hdl32e_first120.pcap");
  EXPECT_EQ(pipeline.sensor(), SensorModel::hdl32e);
  EXPECT_EQ(pipeline.counters().data_packets, 0U);
  EXPECT_GT(pipeline.counters().unsupported_sensor, 90U);
  EXPECT_TRUE(out.frames.empty());
}

TEST(SensorDetection, RealVlp16With0x21IsDetectedAsVlp16) {
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
  test::run_recording(pipeline, "rustlidar_strongest_2014_factory0x21.pcap");
  EXPECT_EQ(pipeline.sensor(), SensorModel::vlp16);
  EXPECT_EQ(pipeline.counters().awaiting_detection, SensorDetector::kVotesNeeded);
  EXPECT_EQ(pipeline.counters().data_packets, 84U - SensorDetector::kVotesNeeded);
}

TEST(SensorDetection, ConfiguredModelOverridesDetection) {
  static SensorPipeline pipeline;
  PipelineConfig config;
  config.sensor = SensorModel::vlp16;
  ASSERT_EQ(pipeline.configure(config), Status::ok);
  const auto packets = stream_with_product(0x21, 10);
  test::run_packets(pipeline, packets);
  EXPECT_EQ(pipeline.counters().awaiting_detection, 0U);
  EXPECT_EQ(pipeline.counters().data_packets, 10U);
}

TEST(SensorDetection, PuckHiResUsesItsOwnElevationTable) {
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
  const auto packets = stream_with_product(0x24, 2);
  const test::RunOutput out = test::run_packets(pipeline, packets, true);
  ASSERT_FALSE(out.frame_points.empty());
  ASSERT_FALSE(out.frame_points[0].empty());
  for (const Point& p : out.frame_points[0]) {
    EXPECT_LE(std::abs(p.elevation_cdeg), 1000);
    if (p.laser == 15) {
      EXPECT_EQ(p.elevation_cdeg, 1000);
    }
  }
}

}  // namespace
}  // namespace lidarwx
