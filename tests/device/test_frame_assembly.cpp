#include <gtest/gtest.h>

#include "lidarwx/sensor_pipeline.hpp"
#include "support/packet_builder.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx {
namespace {

using test::Packet;
using test::PacketStream;
using test::StreamSpec;
using vlp16::ReturnMode;

// One return per record, 5 m away: with the default ROI, a forward wedge lies inside.
test::GroupFiller five_metres(ReturnMode mode) {
  return test::uniform_filler(mode, {2500, 50}, {2600, 20});
}

SensorPipeline& fresh(const PipelineConfig& config = PipelineConfig{}) {
  static SensorPipeline pipeline;
  EXPECT_EQ(pipeline.configure(config), Status::ok);
  return pipeline;
}

TEST(FrameAssembly, OneCompleteFramePerRevolutionWithPartialEndsFlagged) {
  StreamSpec spec;  // 600 rpm, strongest: ~75.4 packets per revolution
  SensorPipeline& p = fresh();
  const auto out = test::run_packets(p, test::make_stream(spec, 400, five_metres(spec.mode)));
  ASSERT_GE(out.frames.size(), 6U);
  EXPECT_FALSE(out.frames.front().info.begun_at_cut);
  EXPECT_FALSE(out.frames.front().info.complete);
  EXPECT_FALSE(out.frames.back().info.ended_at_cut);
  EXPECT_FALSE(out.frames.back().info.complete);
  for (std::size_t i = 1; i + 1 < out.frames.size(); ++i) {
    const FrameInfo& f = out.frames[i].info;
    EXPECT_TRUE(f.complete) << "frame " << i;
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.coverage_cdeg, 36000U);
    EXPECT_EQ(f.missing_packets, 0U);
    EXPECT_GE(f.packets, 75U);
    EXPECT_LE(f.packets, 77U);  // the packets holding the cut count in both frames
  }
  EXPECT_EQ(p.counters().frames, out.frames.size());
  EXPECT_EQ(p.counters().incomplete_frames, 2U);
}

TEST(FrameAssembly, DualReturnRevolutionsAreCompleteToo) {
  StreamSpec spec;
  spec.mode = ReturnMode::dual;
  SensorPipeline& p = fresh();
  const auto out = test::run_packets(p, test::make_stream(spec, 700, five_metres(spec.mode)));
  ASSERT_GE(out.frames.size(), 5U);
  for (std::size_t i = 1; i + 1 < out.frames.size(); ++i) {
    EXPECT_TRUE(out.frames[i].info.complete) << "frame " << i;
    EXPECT_GE(out.frames[i].info.packets, 150U);
    EXPECT_EQ(out.frames[i].info.return_mode, ReturnMode::dual);
  }
}

TEST(FrameAssembly, LostPacketsAreCountedAndMakeTheFrameIncomplete) {
  StreamSpec spec;
  PacketStream stream(spec);
  std::vector<Packet> packets;
  for (int i = 0; i < 400; ++i) {
    if (i == 200) {
      stream.skip(3);
    }
    packets.push_back(stream.next(five_metres(spec.mode)));
  }
  SensorPipeline& p = fresh();
  const auto out = test::run_packets(p, packets);
  EXPECT_EQ(p.counters().missing_packets, 3U);
  int with_loss = 0;
  for (std::size_t i = 1; i + 1 < out.frames.size(); ++i) {
    const FrameInfo& f = out.frames[i].info;
    if (f.missing_packets > 0) {
      ++with_loss;
      EXPECT_EQ(f.missing_packets, 3U);
      EXPECT_FALSE(f.complete);
      EXPECT_LT(f.coverage_cdeg, 36000U);
    } else {
      EXPECT_TRUE(f.complete) << "frame " << i;
    }
  }
  EXPECT_EQ(with_loss, 1);
}

TEST(FrameAssembly, FramesAreCutAtTheConfiguredAzimuth) {
  for (const std::uint16_t cut : {std::uint16_t{0}, std::uint16_t{9000}, std::uint16_t{18000}, std::uint16_t{35990}}) {
    PipelineConfig config;
    config.cut_azimuth_cdeg = cut;
    SensorPipeline& p = fresh(config);
    StreamSpec spec;
    spec.start_azimuth_cdeg = 12345;
    const auto out =
        test::run_packets(p, test::make_stream(spec, 300, five_metres(spec.mode)), true);
    ASSERT_GE(out.frame_points.size(), 3U);
    for (std::size_t f = 1; f + 1 < out.frame_points.size(); ++f) {
      // A frame starts at the first azimuth group (block) at or past the cut: its first
      // point lies within one block step after the cut.
      const auto& pts = out.frame_points[f];
      ASSERT_FALSE(pts.empty());
      const std::uint32_t rel = (pts.front().azimuth_cdeg + 36000U - cut) % 36000U;
      EXPECT_LE(rel, 60U) << "cut " << cut << " frame " << f;
      // Its last block starts before the cut; its later firings may lie past it (at most
      // 39/48 of a block step, about 33 cdeg at 600 rpm).
      const std::uint32_t last_rel = (pts.back().azimuth_cdeg + 36000U - cut) % 36000U;
      EXPECT_TRUE(last_rel >= 35900U || last_rel <= 33U) << "cut " << cut << " frame " << f;
    }
  }
}

TEST(FrameAssembly, TheForwardRoiIsNotSplitByTheDefaultCut) {
  SensorPipeline& p = fresh();
  StreamSpec spec;
  const auto out = test::run_packets(p, test::make_stream(spec, 400, five_metres(spec.mode)));
  // Every complete frame sees the whole forward wedge: the same ROI count each time.
  std::uint32_t n = 0;
  for (std::size_t i = 1; i + 1 < out.frames.size(); ++i) {
    const std::uint32_t ni = out.frames[i].moments.count[0];
    EXPECT_GT(ni, 100U);
    if (n != 0U) {
      EXPECT_NEAR(static_cast<double>(ni), static_cast<double>(n), 0.03 * n);
    }
    n = ni;
  }
}

TEST(FrameAssembly, AStationarySensorIsCutAtTheFrameLengthLimit) {
  PipelineConfig config;
  config.max_packets_per_frame = 50;
  SensorPipeline& p = fresh(config);
  StreamSpec spec;
  spec.rpm = 0.0;
  const auto out = test::run_packets(p, test::make_stream(spec, 120, five_metres(spec.mode)));
  ASSERT_EQ(out.frames.size(), 3U);
  EXPECT_TRUE(out.frames[0].info.overlong);
  EXPECT_EQ(out.frames[0].info.packets, 50U);
  EXPECT_TRUE(out.frames[1].info.overlong);
  EXPECT_FALSE(out.frames[2].info.overlong);
  EXPECT_EQ(p.counters().overlong_frames, 2U);
  for (const FrameResult& f : out.frames) {
    EXPECT_FALSE(f.info.complete);
  }
}

TEST(FrameAssembly, DuplicatePacketsAreSkippedNotCountedTwice) {
  StreamSpec spec;
  const auto packets = test::make_stream(spec, 200, five_metres(spec.mode));
  std::vector<Packet> doubled;
  for (const Packet& pk : packets) {
    doubled.push_back(pk);
    doubled.push_back(pk);  // a replay tool sending everything twice
  }
  SensorPipeline& a = fresh();
  const auto once = test::run_packets(a, packets);
  const std::uint32_t n_once = once.frames[1].moments.count[0];
  SensorPipeline& b = fresh();
  const auto twice = test::run_packets(b, doubled);
  EXPECT_EQ(b.counters().timestamp_regressions, 200U);
  ASSERT_EQ(twice.frames.size(), once.frames.size());
  EXPECT_EQ(twice.frames[1].moments.count[0], n_once);
  EXPECT_TRUE(twice.frames[1].info.complete);
}

TEST(FrameAssembly, AReturnModeChangeClosesTheFrame) {
  StreamSpec strongest;
  StreamSpec dual;
  dual.mode = ReturnMode::dual;
  dual.start_timestamp_us = strongest.start_timestamp_us + 100 * 1328;
  dual.start_azimuth_cdeg = 100 * 12 * 39.8;
  auto packets = test::make_stream(strongest, 100, five_metres(strongest.mode));
  const auto tail = test::make_stream(dual, 100, five_metres(dual.mode));
  packets.insert(packets.end(), tail.begin(), tail.end());
  SensorPipeline& p = fresh();
  const auto out = test::run_packets(p, packets);
  bool saw_strongest = false;
  bool saw_dual_echo2 = false;
  for (const FrameResult& f : out.frames) {
    if (f.info.return_mode == ReturnMode::dual) {
      saw_dual_echo2 |= f.moments.count[1] > 0U;
    } else {
      saw_strongest = true;
      EXPECT_EQ(f.moments.count[1], 0U);  // no dual returns leaked into a strongest frame
    }
  }
  EXPECT_TRUE(saw_strongest);
  EXPECT_TRUE(saw_dual_echo2);
  EXPECT_FALSE(out.frames[1].info.ended_at_cut);  // closed by the mode change, not a cut
}

TEST(FrameAssembly, FrameTimesComeFromPacketStampsAndHostTime) {
  SensorPipeline& p = fresh();
  StreamSpec spec;
  spec.start_timestamp_us = 3599000000U;  // one second before the top of the hour
  const auto packets = test::make_stream(spec, 1500, five_metres(spec.mode));
  const std::int64_t hour = 490000LL * 3600000000LL;
  std::vector<FrameResult> frames;
  for (const Packet& pk : packets) {
    const std::int64_t host = hour - 1000000;  // the host clock sits just before the hour
    const DatagramOutcome o = p.process_datagram(pk.data(), pk.size(), host);
    for (std::uint8_t i = 0; i < o.frames_completed; ++i) {
      frames.push_back(p.completed_frame(i));
    }
  }
  ASSERT_GE(frames.size(), 15U);
  for (std::size_t i = 2; i < frames.size(); ++i) {  // frame 0 is a partial revolution
    const std::int64_t dt = frames[i].info.start_time_us - frames[i - 1].info.start_time_us;
    EXPECT_GT(dt, 90000) << i;  // monotonic across the top-of-hour wrap
    EXPECT_LT(dt, 110000) << i;
  }
  EXPECT_LT(frames.front().info.start_time_us, hour);
  EXPECT_GT(frames.back().info.start_time_us, hour);
}

}  // namespace
}  // namespace lidarwx

namespace lidarwx {
namespace {

// LIDARWX_ASSERT guards completed_frame(i): in the builds that test, an index beyond the
// frames the last call completed stops the program; without asserts it reads a valid slot.
TEST(FrameAssemblyDeathTest, CompletedFrameBeyondTheCountIsAnAssertion) {
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
#if defined(LIDARWX_ENABLE_ASSERTS)
  EXPECT_DEATH((void)pipeline.completed_frame(0), "");
  EXPECT_DEATH((void)pipeline.completed_frame(7), "");
#else
  EXPECT_EQ(&pipeline.completed_frame(7), &pipeline.completed_frame(1));
  GTEST_SKIP() << "asserts are compiled out in this build (LIDARWX_ASSERTS, CMAKE_BUILD_TYPE "
                  "Release or MinSizeRel); the death checks run in the dev and asan builds";
#endif
}

}  // namespace
}  // namespace lidarwx
