// Every PacketCheck outcome on hand-built datagrams, directly and through SensorPipeline:
// a rejected datagram is counted once under its reason and has no effect on the frame.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "lidarwx/point_buffer.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/time_resolution.hpp"
#include "lidarwx/vlp16_decoder.hpp"
#include "lidarwx/vlp16_encoder.hpp"
#include "support/packet_builder.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx {
namespace {

using test::Packet;
using vlp16::PacketCheck;
using vlp16::PacketLayout;
using vlp16::ReturnMode;
using vlp16::ReturnModeSetting;

constexpr std::uint16_t kMaxStep = 200;
constexpr std::uint8_t kVlp16Product = static_cast<std::uint8_t>(vlp16::ProductId::vlp16);

std::uint16_t u16(int value) { return static_cast<std::uint16_t>(value); }

// Valid packet: groups from `first` in steps of `step` (wrapping at 36000).
Packet make_packet(ReturnMode mode, int first = 1000, int step = 40,
                   std::uint32_t timestamp_us = 5000) {
  Packet p{};
  vlp16::init_data_packet(p.data(), mode, kVlp16Product, timestamp_us);
  const std::size_t groups = mode == ReturnMode::dual ? 6 : 12;
  for (std::size_t g = 0; g < groups; ++g) {
    vlp16::set_group_azimuth(p.data(), mode, g, u16((first + step * static_cast<int>(g)) % 36000));
  }
  return p;
}

void set_block_azimuth(Packet& p, std::size_t block, int azimuth) {
  vlp16::write_u16(p.data() + block * vlp16::kBlockSize + 2, u16(azimuth));
}

PacketCheck check(const std::uint8_t* data, std::size_t size,
                  ReturnModeSetting setting = ReturnModeSetting::from_packet,
                  std::uint16_t max_step = kMaxStep, PacketLayout* layout_out = nullptr) {
  PacketLayout layout{};
  const PacketCheck result = vlp16::check_data_packet(data, size, setting, max_step, layout);
  if (layout_out != nullptr) {
    *layout_out = layout;
  }
  return result;
}

PacketCheck check(const Packet& p, ReturnModeSetting setting = ReturnModeSetting::from_packet,
                  std::uint16_t max_step = kMaxStep, PacketLayout* layout = nullptr) {
  return check(p.data(), p.size(), setting, max_step, layout);
}

// ---- check_data_packet ---------------------------------------------------------------------

TEST(PacketCheck, ValidPacketsOfEveryModeAreAcceptedWithTheirLayout) {
  for (const ReturnMode mode : {ReturnMode::strongest, ReturnMode::last, ReturnMode::dual}) {
    SCOPED_TRACE(static_cast<int>(mode));
    PacketLayout layout{};
    ASSERT_EQ(check(make_packet(mode), ReturnModeSetting::from_packet, kMaxStep, &layout),
              PacketCheck::ok);
    EXPECT_EQ(layout.mode, mode);
    EXPECT_EQ(layout.timestamp_us, 5000U);
    const std::size_t groups = mode == ReturnMode::dual ? 6 : 12;
    ASSERT_EQ(layout.groups, groups);
    for (std::size_t g = 0; g < groups; ++g) {
      EXPECT_EQ(layout.azimuth[g], 1000 + 40 * g);
      EXPECT_EQ(layout.step[g], 40);
    }
  }
}

TEST(PacketCheck, BlockFlagIsBytesFFEEOnTheWire) {
  const Packet p = make_packet(ReturnMode::strongest);
  for (std::size_t b = 0; b < 12; ++b) {
    EXPECT_EQ(p[b * 100], 0xFF);
    EXPECT_EQ(p[b * 100 + 1], 0xEE);
  }
  EXPECT_EQ(check(p), PacketCheck::ok);
}

TEST(PacketCheck, WrongSizesAreRejected) {
  const Packet p = make_packet(ReturnMode::strongest);
  std::vector<std::uint8_t> longer(p.begin(), p.end());
  longer.push_back(0);
  EXPECT_EQ(check(p.data(), 1205), PacketCheck::wrong_size);
  EXPECT_EQ(check(longer.data(), 1207), PacketCheck::wrong_size);
  EXPECT_EQ(check(p.data(), 0), PacketCheck::wrong_size);
  EXPECT_EQ(check(p.data(), vlp16::kPositionPacketSize), PacketCheck::wrong_size);
  EXPECT_EQ(check(nullptr, 1206), PacketCheck::wrong_size);
  EXPECT_EQ(check(p.data(), 1206), PacketCheck::ok);
}

TEST(PacketCheck, AnyBadBlockFlagIsRejected) {
  for (std::size_t b = 0; b < 12; ++b) {
    for (const std::uint16_t flag : {std::uint16_t{0xFFEE}, std::uint16_t{0xDDFF},
                                     std::uint16_t{0x0000}, std::uint16_t{0xEEFE}}) {
      Packet p = make_packet(ReturnMode::strongest);
      vlp16::write_u16(p.data() + b * 100, flag);
      EXPECT_EQ(check(p), PacketCheck::bad_block_flag) << "block " << b << " flag " << flag;
    }
  }
}

TEST(PacketCheck, AzimuthOf36000OrMoreIsRejected) {
  for (const int azimuth : {36000, 36001, 65535}) {
    for (const std::size_t b : {std::size_t{0}, std::size_t{11}}) {
      Packet p = make_packet(ReturnMode::strongest);
      set_block_azimuth(p, b, azimuth);
      EXPECT_EQ(check(p), PacketCheck::bad_azimuth) << azimuth << " in block " << b;
    }
  }
  // 35999 is the largest valid value.
  Packet p = make_packet(ReturnMode::strongest, 35999 - 11 * 40, 40);
  PacketLayout layout{};
  ASSERT_EQ(check(p, ReturnModeSetting::from_packet, kMaxStep, &layout), PacketCheck::ok);
  EXPECT_EQ(layout.azimuth[11], 35999);
}

TEST(PacketCheck, UnknownReturnModeByteIsRejectedWhenTheModeComesFromThePacket) {
  for (const int byte : {0x00, 0x36, 0x3A, 0xFF}) {
    Packet p = make_packet(ReturnMode::strongest);
    p[vlp16::kReturnModeOffset] = static_cast<std::uint8_t>(byte);
    EXPECT_EQ(check(p), PacketCheck::unknown_return_mode) << byte;
  }
}

TEST(PacketCheck, ConfiguredModeAcceptsAnUnsetOrGarbageByte) {
  const struct {
    ReturnModeSetting setting;
    ReturnMode mode;
  } cases[] = {{ReturnModeSetting::strongest, ReturnMode::strongest},
               {ReturnModeSetting::last, ReturnMode::last},
               {ReturnModeSetting::dual, ReturnMode::dual}};
  for (const auto& c : cases) {
    for (const int byte : {0x00, 0x3A, 0xFF}) {
      Packet p = make_packet(c.mode);
      p[vlp16::kReturnModeOffset] = static_cast<std::uint8_t>(byte);
      PacketLayout layout{};
      EXPECT_EQ(check(p, c.setting, kMaxStep, &layout), PacketCheck::ok) << byte;
      EXPECT_EQ(layout.mode, c.mode);
      EXPECT_EQ(layout.groups, c.mode == ReturnMode::dual ? 6 : 12);
    }
  }
}

TEST(PacketCheck, ConfiguredModeRejectsAByteThatNamesAnotherMode) {
  const ReturnMode modes[] = {ReturnMode::strongest, ReturnMode::last, ReturnMode::dual};
  const ReturnModeSetting settings[] = {ReturnModeSetting::strongest, ReturnModeSetting::last,
                                        ReturnModeSetting::dual};
  for (std::size_t s = 0; s < 3; ++s) {
    for (std::size_t m = 0; m < 3; ++m) {
      // Build the packet in the configured mode (dual pairs valid) but stamp another byte.
      Packet p = make_packet(modes[s]);
      p[vlp16::kReturnModeOffset] = static_cast<std::uint8_t>(modes[m]);
      const PacketCheck expected = s == m ? PacketCheck::ok : PacketCheck::return_mode_mismatch;
      EXPECT_EQ(check(p, settings[s]), expected) << "setting " << s << " byte " << m;
    }
  }
}

TEST(PacketCheck, AzimuthWrapFrom35999To0IsAcceptedInSingleMode) {
  Packet p = make_packet(ReturnMode::strongest, 35995, 1);  // 35995..35999, 0..6
  PacketLayout layout{};
  ASSERT_EQ(check(p, ReturnModeSetting::from_packet, kMaxStep, &layout), PacketCheck::ok);
  EXPECT_EQ(layout.azimuth[4], 35999);
  EXPECT_EQ(layout.azimuth[5], 0);
  EXPECT_EQ(layout.step[4], 1);
  // A realistic step across the wrap: 35980, 35999 + 20 = 19 ...
  Packet q = make_packet(ReturnMode::strongest, 35960, 20);
  set_block_azimuth(q, 2, 35999);
  for (std::size_t b = 3; b < 12; ++b) {
    set_block_azimuth(q, b, static_cast<int>(20 * b) - 41);  // 19, 39, ...
  }
  ASSERT_EQ(check(q, ReturnModeSetting::from_packet, kMaxStep, &layout), PacketCheck::ok);
  EXPECT_EQ(layout.step[1], 19);
  EXPECT_EQ(layout.step[2], 20);
  EXPECT_EQ(layout.azimuth[3], 19);
}

TEST(PacketCheck, AzimuthWrapFrom35999To0IsAcceptedInDualMode) {
  Packet p = make_packet(ReturnMode::dual, 35999 - 2 * 40, 40);  // ..., 35999, 39, ...
  PacketLayout layout{};
  ASSERT_EQ(check(p, ReturnModeSetting::from_packet, kMaxStep, &layout), PacketCheck::ok);
  EXPECT_EQ(layout.azimuth[2], 35999);
  EXPECT_EQ(layout.azimuth[3], 39);
  EXPECT_EQ(layout.step[2], 40);
  Packet q = make_packet(ReturnMode::dual, 35997, 1);  // pairs at 35997, 35998, 35999, 0, 1, 2
  ASSERT_EQ(check(q, ReturnModeSetting::from_packet, kMaxStep, &layout), PacketCheck::ok);
  EXPECT_EQ(layout.azimuth[3], 0);
  EXPECT_EQ(layout.step[2], 1);
}

TEST(PacketCheck, StepOfExactlyMaxStepIsAcceptedAndOneMoreIsRejected) {
  for (const ReturnMode mode : {ReturnMode::strongest, ReturnMode::dual}) {
    for (const std::uint16_t max_step : {std::uint16_t{1}, std::uint16_t{80}, kMaxStep}) {
      SCOPED_TRACE(testing::Message() << "mode " << static_cast<int>(mode) << " max " << max_step);
      // Across the wrap too: the step is taken modulo 36000.
      for (const int first : {1000, 35999 - max_step}) {
        EXPECT_EQ(
            check(make_packet(mode, first, max_step), ReturnModeSetting::from_packet, max_step),
            PacketCheck::ok);
        // Only one step (between the first two groups) too large.
        Packet p = make_packet(mode, first, max_step);
        const std::size_t groups = mode == ReturnMode::dual ? 6 : 12;
        for (std::size_t g = 1; g < groups; ++g) {
          vlp16::set_group_azimuth(p.data(), mode, g,
                                   u16((first + max_step * static_cast<int>(g) + 1) % 36000));
        }
        EXPECT_EQ(check(p, ReturnModeSetting::from_packet, max_step),
                  PacketCheck::non_monotonic_azimuth);
      }
    }
  }
}

TEST(PacketCheck, BackwardStepIsRejectedAsNonMonotonic) {
  Packet p = make_packet(ReturnMode::strongest, 1000, 40);
  set_block_azimuth(p, 6, 1000 + 40 * 5 - 1);  // one centi-degree behind block 5
  EXPECT_EQ(check(p), PacketCheck::non_monotonic_azimuth);
  Packet q = make_packet(ReturnMode::dual, 1000, 40);
  vlp16::set_group_azimuth(q.data(), ReturnMode::dual, 5, 1000);  // back to the first pair
  EXPECT_EQ(check(q), PacketCheck::non_monotonic_azimuth);
}

TEST(PacketCheck, RepeatedAzimuthIsAStepOfZeroAndAccepted) {
  // A stalled motor repeats azimuths: a step of 0 is not backwards.
  Packet p = make_packet(ReturnMode::strongest, 1000, 0);
  PacketLayout layout{};
  EXPECT_EQ(check(p, ReturnModeSetting::from_packet, kMaxStep, &layout), PacketCheck::ok);
  EXPECT_EQ(layout.step[11], 0);
}

TEST(PacketCheck, BlocksThatPassAsSingleModeFailAsDualPairs) {
  // Twelve distinct block azimuths are a valid single-mode packet; stamped dual, the
  // blocks of each pair disagree.
  Packet p = make_packet(ReturnMode::strongest, 1000, 40);
  EXPECT_EQ(check(p), PacketCheck::ok);
  // Conversely the same azimuths stamped "dual" fail the pair test.
  p[vlp16::kReturnModeOffset] = static_cast<std::uint8_t>(ReturnMode::dual);
  EXPECT_EQ(check(p), PacketCheck::dual_pair_mismatch);
}

TEST(PacketCheck, DualPairWithDifferentAzimuthsIsRejected) {
  for (std::size_t g = 0; g < 6; ++g) {
    Packet p = make_packet(ReturnMode::dual, 1000, 40);
    set_block_azimuth(p, 2 * g + 1, 1000 + 40 * static_cast<int>(g) + 1);
    EXPECT_EQ(check(p), PacketCheck::dual_pair_mismatch) << "pair " << g;
    EXPECT_EQ(check(p, ReturnModeSetting::dual), PacketCheck::dual_pair_mismatch);
  }
}

TEST(PacketCheck, TimestampOfOneHourOrMoreIsRejected) {
  EXPECT_EQ(check(make_packet(ReturnMode::strongest, 1000, 40, 3599999999U)), PacketCheck::ok);
  EXPECT_EQ(check(make_packet(ReturnMode::strongest, 1000, 40, 3600000000U)),
            PacketCheck::bad_timestamp);
  EXPECT_EQ(check(make_packet(ReturnMode::dual, 1000, 40, 0xFFFFFFFFU)),
            PacketCheck::bad_timestamp);
  EXPECT_EQ(check(make_packet(ReturnMode::dual, 1000, 40, 0U)), PacketCheck::ok);
}

TEST(PacketCheck, RejectionLeavesTheLayoutUntouched) {
  PacketLayout layout{};
  layout.groups = 77;
  Packet p = make_packet(ReturnMode::strongest);
  set_block_azimuth(p, 11, 36000);
  EXPECT_EQ(vlp16::check_data_packet(p.data(), p.size(), ReturnModeSetting::from_packet, kMaxStep,
                                     layout),
            PacketCheck::bad_azimuth);
  EXPECT_EQ(layout.groups, 77);
}

TEST(PacketCheck, EveryOutcomeHasADistinctName) {
  const PacketCheck all[] = {PacketCheck::ok,
                             PacketCheck::wrong_size,
                             PacketCheck::bad_block_flag,
                             PacketCheck::bad_azimuth,
                             PacketCheck::unknown_return_mode,
                             PacketCheck::return_mode_mismatch,
                             PacketCheck::non_monotonic_azimuth,
                             PacketCheck::dual_pair_mismatch,
                             PacketCheck::bad_timestamp};
  std::set<std::string> names;
  for (const PacketCheck c : all) {
    const char* name = vlp16::to_string(c);
    ASSERT_NE(name, nullptr);
    EXPECT_GT(std::strlen(name), 0U);
    names.insert(name);
  }
  EXPECT_EQ(names.size(), 9U);
}

// ---- through SensorPipeline ----------------------------------------------------------------

struct BadDatagram {
  const char* what;
  std::vector<std::uint8_t> bytes;
  ReturnModeSetting setting;
  PacketCheck expected;
  std::uint32_t DecodeCounters::*counter;
};

// Each bad datagram is a corruption of `good`, a packet full of returns inside the ROI,
// so that accepting it by mistake would change the frame.
std::vector<BadDatagram> corruptions_of(const Packet& good) {
  std::vector<BadDatagram> out;
  const std::vector<std::uint8_t> base(good.begin(), good.end());
  auto with = [&](auto&& change) {
    std::vector<std::uint8_t> b = base;
    change(b);
    return b;
  };
  const auto from_packet = ReturnModeSetting::from_packet;
  out.push_back({"truncated 1205", std::vector<std::uint8_t>(base.begin(), base.end() - 1),
                 from_packet, PacketCheck::wrong_size, &DecodeCounters::wrong_size});
  out.push_back({"oversized 1207", with([](auto& b) { b.push_back(0); }), from_packet,
                 PacketCheck::wrong_size, &DecodeCounters::wrong_size});
  out.push_back({"bad flag", with([](auto& b) {
                   b[500] = 0xEE;
                   b[501] = 0xFF;
                 }),
                 from_packet, PacketCheck::bad_block_flag, &DecodeCounters::bad_block_flag});
  out.push_back({"azimuth 36000", with([](auto& b) { vlp16::write_u16(&b[702], 36000); }),
                 from_packet, PacketCheck::bad_azimuth, &DecodeCounters::bad_azimuth});
  out.push_back({"mode byte 0", with([](auto& b) { b[1204] = 0; }), from_packet,
                 PacketCheck::unknown_return_mode, &DecodeCounters::unknown_return_mode});
  out.push_back({"mode last but strongest configured", with([](auto& b) { b[1204] = 0x38; }),
                 ReturnModeSetting::strongest, PacketCheck::return_mode_mismatch,
                 &DecodeCounters::return_mode_mismatch});
  out.push_back({"backward block", with([](auto& b) { vlp16::write_u16(&b[302], 0); }), from_packet,
                 PacketCheck::non_monotonic_azimuth, &DecodeCounters::non_monotonic_azimuth});
  out.push_back({"timestamp 1 h", with([](auto& b) { vlp16::write_u32(&b[1200], 3600000000U); }),
                 from_packet, PacketCheck::bad_timestamp, &DecodeCounters::bad_timestamp});
  return out;
}

constexpr std::uint32_t DecodeCounters::*kRejectCounters[] = {
    &DecodeCounters::wrong_size,           &DecodeCounters::bad_block_flag,
    &DecodeCounters::bad_azimuth,          &DecodeCounters::unknown_return_mode,
    &DecodeCounters::return_mode_mismatch, &DecodeCounters::non_monotonic_azimuth,
    &DecodeCounters::dual_pair_mismatch,   &DecodeCounters::bad_timestamp};

std::uint32_t total_rejections(const DecodeCounters& c) {
  std::uint32_t sum = 0;
  for (const auto counter : kRejectCounters) {
    sum += c.*counter;
  }
  return sum;
}


void configure(SensorPipeline& pipeline, ReturnModeSetting setting) {
  PipelineConfig config;
  config.sensor = SensorModel::vlp16;
  config.return_mode = setting;
  ASSERT_EQ(pipeline.configure(config), Status::ok);
}

// A strongest-mode stream with every record at 5 m: the packets facing forward put
// returns into the default ROI.
std::vector<Packet> forward_stream(std::size_t packets) {
  test::StreamSpec spec;
  spec.mode = ReturnMode::strongest;
  spec.start_azimuth_cdeg = 34000.0;  // crosses 0 (forward) without reaching the 180 deg cut
  return test::make_stream(spec, packets,
                           test::uniform_filler(spec.mode, vlp16::Echo{2500, 40}, vlp16::Echo{}));
}

// Packet 5 of forward_stream() spans azimuths 3.9..8.2 deg: its returns at 5 m lie in the ROI.
constexpr std::size_t kBadAt = 5;

TEST(PipelinePacketCheck, EachRejectionIsCountedOnceUnderItsReasonAndChangesNothing) {
  const std::vector<Packet> stream = forward_stream(20);
  {
    // The good twin of the bad datagrams does put returns into the ROI.
    SensorPipeline probe;
    configure(probe, ReturnModeSetting::from_packet);
    PointBuffer<vlp16::kMaxReturnsPerPacket> points;
    ASSERT_TRUE(
        probe.process_datagram(stream[kBadAt].data(), stream[kBadAt].size(), kNoHostTime, &points)
            .decoded);
    std::size_t in_roi = 0;
    for (const Point& p : points) {
      in_roi += probe.config().roi.contains(p) ? 1U : 0U;
    }
    ASSERT_GT(in_roi, 100U);
  }
  for (const BadDatagram& bad : corruptions_of(stream[kBadAt])) {
    SCOPED_TRACE(bad.what);
    SensorPipeline clean;
    SensorPipeline dirty;
    configure(clean, bad.setting);
    configure(dirty, bad.setting);
    PointBuffer<vlp16::kMaxReturnsPerPacket> points;
    for (std::size_t i = 0; i < stream.size(); ++i) {
      if (i == kBadAt) {
        // The bad datagram arrives where its good twin would have: same timestamp and
        // azimuths, so accepting it would add returns and make the good twin a duplicate.
        points.clear();
        const std::uint32_t frame_before = dirty.open_frame_index();
        const DatagramOutcome outcome =
            dirty.process_datagram(bad.bytes.data(), bad.bytes.size(), kNoHostTime, &points);
        EXPECT_EQ(outcome.check, bad.expected) << vlp16::to_string(outcome.check);
        EXPECT_FALSE(outcome.decoded);
        EXPECT_EQ(outcome.frames_completed, 0);
        EXPECT_TRUE(points.empty());
        EXPECT_EQ(dirty.counters().*bad.counter, 1U);
        EXPECT_EQ(total_rejections(dirty.counters()), 1U);
        EXPECT_EQ(dirty.open_frame_index(), frame_before);
      }
      const DatagramOutcome a =
          clean.process_datagram(stream[i].data(), stream[i].size(), kNoHostTime);
      const DatagramOutcome b =
          dirty.process_datagram(stream[i].data(), stream[i].size(), kNoHostTime);
      ASSERT_TRUE(a.decoded);
      EXPECT_TRUE(b.decoded);
      EXPECT_EQ(a.frames_completed, b.frames_completed);
    }
    ASSERT_EQ(clean.flush(), 1);
    ASSERT_EQ(dirty.flush(), 1);
    const FrameResult& fa = clean.completed_frame(0);
    const FrameResult& fb = dirty.completed_frame(0);
    EXPECT_GT(fa.moments.samples(), 0U);  // the comparison below is not between empty frames
    test::expect_same_moments(fa.moments, fb.moments);
    EXPECT_EQ(fa.info.packets, fb.info.packets);
    EXPECT_EQ(fa.info.missing_packets, fb.info.missing_packets);
    EXPECT_EQ(fa.info.coverage_cdeg, fb.info.coverage_cdeg);
    EXPECT_EQ(dirty.counters().data_packets, clean.counters().data_packets);
    EXPECT_EQ(dirty.counters().datagrams, clean.counters().datagrams + 1U);
    EXPECT_EQ(dirty.counters().timestamp_regressions, 0U);
    EXPECT_EQ(dirty.counters().position_packets, 0U);
  }
}

TEST(PipelinePacketCheck, DualPairMismatchIsCounted) {
  SensorPipeline pipeline;
  configure(pipeline, ReturnModeSetting::from_packet);
  Packet p = make_packet(ReturnMode::dual);
  set_block_azimuth(p, 7, 1000 + 3 * 40 + 1);
  const DatagramOutcome outcome = pipeline.process_datagram(p.data(), p.size(), kNoHostTime);
  EXPECT_EQ(outcome.check, PacketCheck::dual_pair_mismatch);
  EXPECT_FALSE(outcome.decoded);
  EXPECT_EQ(pipeline.counters().dual_pair_mismatch, 1U);
  EXPECT_EQ(total_rejections(pipeline.counters()), 1U);
  EXPECT_EQ(pipeline.counters().data_packets, 0U);
}

TEST(PipelinePacketCheck, PositionPacketsAreCountedSeparatelyAndNeverAsMalformed) {
  SensorPipeline pipeline;
  configure(pipeline, ReturnModeSetting::from_packet);
  std::vector<std::uint8_t> position(vlp16::kPositionPacketSize, 0);
  vlp16::write_u32(&position[198], 1234567U);  // timestamp field of a position packet
  for (int i = 0; i < 3; ++i) {
    const DatagramOutcome outcome =
        pipeline.process_datagram(position.data(), position.size(), kNoHostTime);
    EXPECT_EQ(outcome.check, PacketCheck::ok);
    EXPECT_FALSE(outcome.decoded);
    EXPECT_EQ(outcome.frames_completed, 0);
  }
  EXPECT_EQ(pipeline.counters().position_packets, 3U);
  EXPECT_EQ(pipeline.counters().datagrams, 3U);
  EXPECT_EQ(pipeline.counters().data_packets, 0U);
  EXPECT_EQ(total_rejections(pipeline.counters()), 0U);
  // Sizes next to 512 are not position packets.
  std::vector<std::uint8_t> near(513, 0);
  EXPECT_EQ(pipeline.process_datagram(near.data(), 511, kNoHostTime).check,
            PacketCheck::wrong_size);
  EXPECT_EQ(pipeline.process_datagram(near.data(), 513, kNoHostTime).check,
            PacketCheck::wrong_size);
  EXPECT_EQ(pipeline.counters().position_packets, 3U);
  EXPECT_EQ(pipeline.counters().wrong_size, 2U);
}

TEST(PipelinePacketCheck, EmptyAndNullDatagramsAreSafeAndCountedAsWrongSize) {
  SensorPipeline pipeline;
  configure(pipeline, ReturnModeSetting::from_packet);
  const std::uint8_t one = 0;
  PointBuffer<4> points;
  EXPECT_EQ(pipeline.process_datagram(&one, 0, kNoHostTime, &points).check,
            PacketCheck::wrong_size);
  EXPECT_EQ(pipeline.process_datagram(nullptr, 0, kNoHostTime, &points).check,
            PacketCheck::wrong_size);
  EXPECT_EQ(pipeline.process_datagram(nullptr, vlp16::kDataPacketSize, kNoHostTime).check,
            PacketCheck::wrong_size);
  // A null pointer with the position size must not be read either.
  EXPECT_EQ(pipeline.process_datagram(nullptr, vlp16::kPositionPacketSize, kNoHostTime).check,
            PacketCheck::wrong_size);
  EXPECT_EQ(pipeline.counters().wrong_size, 4U);
  EXPECT_EQ(pipeline.counters().position_packets, 0U);
  EXPECT_EQ(pipeline.counters().datagrams, 4U);
  EXPECT_TRUE(points.empty());
  // Still working afterwards.
  const Packet good = make_packet(ReturnMode::strongest);
  EXPECT_TRUE(pipeline.process_datagram(good.data(), good.size(), kNoHostTime).decoded);
}

TEST(PipelinePacketCheck, RejectedPacketDoesNotCloseAFrameAtTheCut) {
  // A packet that would cross the 180 deg cut, but with a bad timestamp.
  SensorPipeline pipeline;
  configure(pipeline, ReturnModeSetting::from_packet);
  const Packet before = make_packet(ReturnMode::strongest, 17000, 40, 1000);
  ASSERT_TRUE(pipeline.process_datagram(before.data(), before.size(), kNoHostTime).decoded);
  Packet crossing = make_packet(ReturnMode::strongest, 17800, 40, 3600000000U);
  const DatagramOutcome outcome =
      pipeline.process_datagram(crossing.data(), crossing.size(), kNoHostTime);
  EXPECT_EQ(outcome.check, PacketCheck::bad_timestamp);
  EXPECT_EQ(outcome.frames_completed, 0);
  EXPECT_EQ(pipeline.counters().frames, 0U);
  // The same packet with a valid timestamp does close the frame (so the test can fail).
  vlp16::write_u32(crossing.data() + vlp16::kTimestampOffset, 1000 + 1327);
  EXPECT_EQ(
      pipeline.process_datagram(crossing.data(), crossing.size(), kNoHostTime).frames_completed, 1);
}

}  // namespace
}  // namespace lidarwx
