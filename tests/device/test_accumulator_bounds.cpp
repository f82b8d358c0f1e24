// The accumulator cannot overflow: a frame of the largest allowed length, every return
// of every dual-return packet in the ROI at the maximum range and intensity, gives the
// exact moments (checked against 128-bit sums).
#include <gtest/gtest.h>

#include <cmath>

#include "lidarwx/sensor_pipeline.hpp"
#include "support/packet_builder.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx {
namespace {

using Wide = __int128;

// The largest frame the pipeline accepts, every return inside an ROI that spans all space,
// from a sensor that stands still (so every packet falls into one frame): the worst case.
test::RunOutput run_worst_case(vlp16::Echo strongest, vlp16::Echo last, bool collect_points) {
  PipelineConfig config;
  config.max_packets_per_frame = kMaxPacketsPerFrameLimit;
  config.roi = RoiBox{-200000, 200000, -200000, 200000, -200000, 200000, 0};
  static SensorPipeline pipeline;
  EXPECT_EQ(pipeline.configure(config), Status::ok);
  test::StreamSpec spec;
  spec.mode = vlp16::ReturnMode::dual;
  spec.rpm = 0.0;
  spec.start_azimuth_cdeg = 4500;
  const auto packets = test::make_stream(spec, kMaxPacketsPerFrameLimit,
                                         test::uniform_filler(spec.mode, strongest, last));
  return test::run_packets(pipeline, packets, collect_points);
}

TEST(AccumulatorBounds, WorstCaseDualFrameAtMaximumRangeAndIntensityIsExact) {
  // Distinct pairs: 65535 (strongest) and 65534 (last), both 255, every record.
  const test::RunOutput out = run_worst_case({65535, 255}, {65534, 255}, true);
  ASSERT_EQ(out.frames.size(), 1U);
  const RoiMoments& m = out.frames[0].moments;
  const std::vector<Point>& pts = out.frame_points[0];
  ASSERT_EQ(pts.size(), std::size_t{kMaxPacketsPerFrameLimit} * vlp16::kMaxReturnsPerPacket);

  Wide sx = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0, sr = 0, si2 = 0;
  for (const Point& p : pts) {
    sx += p.x_mm;
    sxx += Wide{p.x_mm} * p.x_mm;
    syy += Wide{p.y_mm} * p.y_mm;
    szz += Wide{p.z_mm} * p.z_mm;
    sxy += Wide{p.x_mm} * p.y_mm;
    sxz += Wide{p.x_mm} * p.z_mm;
    syz += Wide{p.y_mm} * p.z_mm;
    sr += p.distance_mm;
    si2 += Wide{p.intensity} * p.intensity;
  }
  EXPECT_EQ(m.samples(), pts.size());
  EXPECT_TRUE(Wide{m.sum_x} == sx);
  EXPECT_TRUE(Wide{m.sum_xx} == sxx);
  EXPECT_TRUE(Wide{m.sum_yy} == syy);
  EXPECT_TRUE(Wide{m.sum_zz} == szz);
  EXPECT_TRUE(Wide{m.sum_xy} == sxy);
  EXPECT_TRUE(Wide{m.sum_xz} == sxz);
  EXPECT_TRUE(Wide{m.sum_yz} == syz);
  EXPECT_TRUE(Wide{m.sum_range_mm[0]} + Wide{m.sum_range_mm[1]} == sr);
  EXPECT_TRUE(Wide{m.sum_intensity_sq} == si2);
  // And the documented headroom: the largest sum stays below 2^54.
  EXPECT_LT(static_cast<double>(sxx + syy + szz), std::ldexp(1.0, 54));
  EXPECT_TRUE(out.frames[0].info.overlong == false);
  const FeatureVector& f = out.frames[0].features;
  EXPECT_NEAR(f[Feature::mean_r_echo1], 131.070, 1e-9);
  EXPECT_NEAR(f[Feature::mean_r_echo2], 131.068, 1e-9);
  EXPECT_DOUBLE_EQ(f[Feature::mean_intensity], 255.0);
}

TEST(AccumulatorBounds, IdenticalPairsAtMaximumCountTwiceWithoutOverflow) {
  const test::RunOutput out = run_worst_case({65535, 255}, {65535, 255}, false);
  ASSERT_EQ(out.frames.size(), 1U);
  const RoiMoments& m = out.frames[0].moments;
  const std::uint64_t records = std::uint64_t{kMaxPacketsPerFrameLimit} * vlp16::kMaxReturnsPerPacket;
  EXPECT_EQ(m.samples(), records);
  EXPECT_EQ(m.sum_intensity_sq, records * 255U * 255U);
  EXPECT_EQ(m.sum_range_mm[0], records / 2U * 131070U);
}

}  // namespace
}  // namespace lidarwx
