#include <gtest/gtest.h>

#include "lidarwx/sensor_pipeline.hpp"

namespace lidarwx {
namespace {

TEST(PipelineConfig, DefaultIsValidAndMatchesThePaper) {
  const PipelineConfig c;
  EXPECT_EQ(validate(c), Status::ok);
  EXPECT_EQ(c.roi.x_min_mm, 0);
  EXPECT_EQ(c.roi.x_max_mm, 20000);
  EXPECT_EQ(c.roi.y_min_mm, -1500);
  EXPECT_EQ(c.roi.y_max_mm, 1500);
  EXPECT_EQ(c.dual_counting, DualCounting::paper);
}

TEST(PipelineConfig, RejectsOutOfRangeValues) {
  auto with = [](auto change) {
    PipelineConfig c;
    change(c);
    return validate(c);
  };
  EXPECT_EQ(with([](PipelineConfig& c) { c.cut_azimuth_cdeg = 36000; }), Status::invalid_argument);
  EXPECT_EQ(with([](PipelineConfig& c) { c.max_packets_per_frame = 0; }), Status::invalid_argument);
  EXPECT_EQ(with([](PipelineConfig& c) { c.max_packets_per_frame = kMaxPacketsPerFrameLimit + 1; }),
            Status::invalid_argument);
  EXPECT_EQ(with([](PipelineConfig& c) { c.max_step_cdeg = 0; }), Status::invalid_argument);
  EXPECT_EQ(with([](PipelineConfig& c) { c.max_step_cdeg = 301; }), Status::invalid_argument);
  EXPECT_EQ(with([](PipelineConfig& c) { c.roi.x_min_mm = 30000; }), Status::invalid_argument);
  EXPECT_EQ(with([](PipelineConfig& c) { c.roi.z_max_mm = 200001; }), Status::invalid_argument);
  EXPECT_EQ(with([](PipelineConfig& c) { c.roi.min_range_mm = 200001; }), Status::invalid_argument);
  EXPECT_EQ(with([](PipelineConfig& c) { c.sensor = SensorModel::hdl32e; }), Status::unsupported);
  EXPECT_EQ(with([](PipelineConfig& c) { c.max_packets_per_frame = kMaxPacketsPerFrameLimit; }),
            Status::ok);
}

TEST(PipelineConfig, ARejectedConfigurationLeavesThePipelineAsItWas) {
  static SensorPipeline pipeline;
  PipelineConfig good;
  good.cut_azimuth_cdeg = 9000;
  ASSERT_EQ(pipeline.configure(good), Status::ok);
  PipelineConfig bad;
  bad.roi.y_min_mm = 5000;
  EXPECT_EQ(pipeline.configure(bad), Status::invalid_argument);
  EXPECT_EQ(pipeline.config().cut_azimuth_cdeg, 9000);
}

}  // namespace
}  // namespace lidarwx
