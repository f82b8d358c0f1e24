// Field faults of packet timing (issue 13): stamps that jump (sensor reboot, time resync,
// looped replay) begin a new timeline instead of blinding the pipeline; a stray old, far
// future or duplicated packet is still skipped; packets a slot or two late are put back in
// firing order by the reorder window; position packets and product bytes are checked.
// docs/frame-assembly.md describes the rules these tests pin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <vector>

#include "lidarwx/cyclic_task.hpp"
#include "lidarwx/lidarwx_c.h"
#include "lidarwx/sensor_pipeline.hpp"
#include "support/cyclic_fakes.hpp"
#include "support/packet_builder.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx {
namespace {

using test::Packet;

constexpr std::uint32_t kHourUs = vlp16::kMicrosecondsPerHour;

// The real recording as raw payloads (400 packets, 600 rpm strongest, 0.53 s).
const std::vector<Packet>& recording() {
  static const std::vector<Packet> packets = [] {
    std::vector<Packet> out;
    std::ifstream in(test::test_data_path("einride_strongest_400pkts.bin"), std::ios::binary);
    Packet p{};
    while (in.read(reinterpret_cast<char*>(p.data()), static_cast<std::streamsize>(p.size()))) {
      out.push_back(p);
    }
    return out;
  }();
  EXPECT_EQ(packets.size(), 400U);
  return packets;
}

std::uint32_t stamp(const Packet& p) { return vlp16::packet_timestamp_us(p.data()); }

void set_stamp(Packet& p, std::uint32_t us) { vlp16::write_u32(&p[vlp16::kTimestampOffset], us); }

// Packets from `from` on moved by `shift_us` (negative: back), modulo the hour.
std::vector<Packet> with_jump(std::vector<Packet> packets, std::size_t from,
                              std::int64_t shift_us) {
  for (std::size_t i = from; i < packets.size(); ++i) {
    const std::int64_t t = (std::int64_t{stamp(packets[i])} + shift_us) % kHourUs + kHourUs;
    set_stamp(packets[i], static_cast<std::uint32_t>(t % kHourUs));
  }
  return packets;
}

PipelineConfig config_with_window(std::uint8_t depth) {
  PipelineConfig c;
  c.sensor = SensorModel::vlp16;
  c.reorder_depth = depth;
  return c;
}

SensorPipeline& fresh(const PipelineConfig& config) {
  static SensorPipeline pipeline;  // 5.7 KB: static, as on the target
  EXPECT_EQ(pipeline.configure(config), Status::ok);
  return pipeline;
}

std::size_t complete_frames(const std::vector<FrameResult>& frames) {
  return static_cast<std::size_t>(std::count_if(
      frames.begin(), frames.end(), [](const FrameResult& f) { return f.info.complete; }));
}

void expect_same_frames(const std::vector<FrameResult>& a, const std::vector<FrameResult>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].info.complete, b[i].info.complete) << "frame " << i;
    EXPECT_EQ(a[i].info.packets, b[i].info.packets) << "frame " << i;
    EXPECT_EQ(a[i].info.missing_packets, b[i].info.missing_packets) << "frame " << i;
    test::expect_same_moments(a[i].moments, b[i].moments);
    EXPECT_EQ(std::memcmp(&a[i].isolated, &b[i].isolated, sizeof a[i].isolated), 0) << i;
    EXPECT_EQ(std::memcmp(a[i].features.value.data(), b[i].features.value.data(),
                          sizeof(double) * kFeatureCount), 0)
        << "frame " << i;
    EXPECT_EQ(a[i].features.valid_mask, b[i].features.valid_mask) << "frame " << i;
  }
}

// Runs the packets; frames_in_pass[k] gets the frames completed while pass k was fed.
std::vector<std::vector<FrameResult>> run_in_passes(SensorPipeline& p,
                                                    const std::vector<Packet>& pass,
                                                    int passes) {
  std::vector<std::vector<FrameResult>> out(static_cast<std::size_t>(passes));
  for (int k = 0; k < passes; ++k) {
    for (const Packet& pk : pass) {
      const DatagramOutcome o = p.process_datagram(pk.data(), pk.size(), kNoHostTime);
      for (std::uint8_t i = 0; i < o.frames_completed; ++i) {
        out[static_cast<std::size_t>(k)].push_back(p.completed_frame(i));
      }
    }
  }
  for (std::uint8_t n = p.flush(); n > 0; n = p.flush()) {
    for (std::uint8_t i = 0; i < n; ++i) {
      out.back().push_back(p.completed_frame(i));
    }
  }
  return out;
}

class Timeline : public ::testing::TestWithParam<std::uint8_t> {};  // reorder depth

TEST_P(Timeline, ALoopedRecordingKeepsGivingCompleteFramesInEveryPass) {
  SensorPipeline& once = fresh(config_with_window(GetParam()));
  const std::size_t alone = complete_frames(test::run_packets(once, recording()).frames);
  ASSERT_GE(alone, 3U);
  SensorPipeline& p = fresh(config_with_window(GetParam()));
  const auto passes = run_in_passes(p, recording(), 3);
  for (std::size_t k = 0; k < passes.size(); ++k) {
    // Each loop costs at most the revolution the jump falls in.
    EXPECT_GE(complete_frames(passes[k]) + 1U, alone) << "pass " << k;
  }
  EXPECT_EQ(p.counters().timeline_resyncs, 2U);
  EXPECT_EQ(p.counters().reordered_packets, 0U);  // a loop is not out of order
  EXPECT_EQ(p.counters().missing_packets, 0U);
  // Per loop the kResyncPackets - 1 packets that confirm the new timeline are skipped.
  EXPECT_EQ(p.counters().timestamp_regressions, 2U * (kResyncPackets - 1U));
  EXPECT_EQ(p.counters().data_packets, 3U * 400U - p.counters().timestamp_regressions);
}

TEST_P(Timeline, AJumpBackOrFarForwardMidFrameCostsAtMostOneCompleteFrame) {
  SensorPipeline& once = fresh(config_with_window(GetParam()));
  const std::size_t alone = complete_frames(test::run_packets(once, recording()).frames);
  constexpr std::int64_t kMinute = 60000000;
  for (const std::int64_t shift : {std::int64_t{-2000000}, -30 * kMinute, 20 * kMinute,
                                   std::int64_t{11000000}}) {
    SensorPipeline& p = fresh(config_with_window(GetParam()));
    // Packet 220 lies mid-frame (about 40 % into the fourth revolution).
    const auto out = test::run_packets(p, with_jump(recording(), 220, shift));
    EXPECT_GE(complete_frames(out.frames) + 1U, alone) << "shift " << shift;
    EXPECT_EQ(p.counters().timeline_resyncs, 1U) << "shift " << shift;
    EXPECT_EQ(p.counters().missing_packets, 0U) << "shift " << shift;
    EXPECT_EQ(p.counters().timestamp_regressions, kResyncPackets - 1U) << "shift " << shift;
    // The frame the jump falls in holds both timelines: flagged for the tracker.
    const auto spanning = std::count_if(out.frames.begin(), out.frames.end(),
                                        [](const FrameResult& f) {
                                          return f.info.spans_timelines && !f.info.complete;
                                        });
    EXPECT_EQ(spanning, 1) << "shift " << shift;
  }
}

TEST_P(Timeline, StrayOldFutureAndDuplicatedPacketsAreSkippedAndTheStreamGoesOn) {
  SensorPipeline& clean = fresh(config_with_window(GetParam()));
  const auto reference = test::run_packets(clean, recording()).frames;
  std::vector<Packet> dirty = recording();
  Packet future = dirty[100];
  set_stamp(future, (stamp(future) + 20U * 60000000U) % kHourUs);  // 20 min ahead
  Packet stale_pair_a = dirty[10];
  Packet stale_pair_b = dirty[11];  // two consecutive old ones: still no new timeline
  dirty.insert(dirty.begin() + 300, dirty[299]);  // a duplicate
  dirty.insert(dirty.begin() + 200, {stale_pair_a, stale_pair_b});
  dirty.insert(dirty.begin() + 101, future);
  dirty.insert(dirty.begin() + 50, dirty[20]);  // one stray old packet
  SensorPipeline& p = fresh(config_with_window(GetParam()));
  const auto out = test::run_packets(p, dirty);
  EXPECT_EQ(p.counters().timestamp_regressions, 5U);
  EXPECT_EQ(p.counters().timeline_resyncs, 0U);
  EXPECT_EQ(p.counters().missing_packets, 0U);
  EXPECT_EQ(p.counters().data_packets, 400U);
  expect_same_frames(out.frames, reference);
}

TEST_P(Timeline, AOneSecondGapForwardCountsExactlyItsMissingPackets) {
  test::StreamSpec spec;
  test::PacketStream stream(spec);
  const auto fill = test::uniform_filler(spec.mode, {2500, 50}, {2600, 20});
  std::vector<Packet> packets;
  for (int i = 0; i < 300; ++i) {
    if (i == 150) {
      stream.skip(754);  // 1.0006 s of packets at 1.327 ms each
    }
    packets.push_back(stream.next(fill));
  }
  SensorPipeline& p = fresh(config_with_window(GetParam()));
  const auto out = test::run_packets(p, packets);
  EXPECT_EQ(p.counters().missing_packets, 754U);
  EXPECT_EQ(p.counters().timeline_resyncs, 0U);
  EXPECT_EQ(p.counters().timestamp_regressions, 0U);
  EXPECT_GE(complete_frames(out.frames), 1U);
}

INSTANTIATE_TEST_SUITE_P(ReorderDepth, Timeline,
                         ::testing::Values(std::uint8_t{0}, std::uint8_t{2}),
                         [](const ::testing::TestParamInfo<std::uint8_t>& param) {
                           return "depth" + std::to_string(param.param);
                         });

TEST(ReorderWindow, OneAndTwoSlotLatePacketsAreDecodedInFiringOrder) {
  SensorPipeline& clean = fresh(config_with_window(2));
  const auto reference = test::run_packets(clean, recording()).frames;
  ASSERT_GE(complete_frames(reference), 3U);
  std::vector<Packet> late = recording();
  std::swap(late[100], late[101]);                       // one slot late
  std::rotate(late.begin() + 250, late.begin() + 251, late.begin() + 253);  // two slots late
  SensorPipeline& p = fresh(config_with_window(2));
  const auto out = test::run_packets(p, late);
  EXPECT_EQ(p.counters().reordered_packets, 2U);
  EXPECT_EQ(p.counters().missing_packets, 0U);
  EXPECT_EQ(p.counters().timestamp_regressions, 0U);
  EXPECT_EQ(p.counters().data_packets, 400U);
  expect_same_frames(out.frames, reference);
}

TEST(ReorderWindow, APacketLaterThanTheWindowIsSkippedAndItsSlotCountedLost) {
  std::vector<Packet> late = recording();
  std::rotate(late.begin() + 250, late.begin() + 251, late.begin() + 254);  // three slots
  SensorPipeline& p = fresh(config_with_window(2));
  (void)test::run_packets(p, late);
  EXPECT_EQ(p.counters().reordered_packets, 0U);
  EXPECT_EQ(p.counters().missing_packets, 1U);
  EXPECT_EQ(p.counters().timestamp_regressions, 1U);
}

TEST(ReorderWindow, InOrderStreamsGiveTheSameFramesWithAndWithoutTheWindow) {
  SensorPipeline& off = fresh(config_with_window(0));
  const auto a = test::run_packets(off, recording()).frames;
  for (const std::uint8_t depth : {std::uint8_t{1}, std::uint8_t{2}, kMaxReorderDepth}) {
    SensorPipeline& on = fresh(config_with_window(depth));
    expect_same_frames(test::run_packets(on, recording()).frames, a);
  }
  // Streams ending at every point of a revolution: flush() hands out the held packets'
  // frames too (a cut among the last held packets gives two frames, over two calls).
  for (std::size_t n = 300; n <= 400; ++n) {
    const std::vector<Packet> head(recording().begin(),
                                   recording().begin() + static_cast<std::ptrdiff_t>(n));
    SensorPipeline& without = fresh(config_with_window(0));
    const auto expected = test::run_packets(without, head).frames;
    SensorPipeline& with = fresh(config_with_window(kMaxReorderDepth));
    expect_same_frames(test::run_packets(with, head).frames, expected);
  }
  PipelineConfig too_deep = config_with_window(kMaxReorderDepth + 1);
  EXPECT_EQ(validate(too_deep), Status::invalid_argument);
}

TEST(ReorderWindow, TheCApiSetsTheWindowAndCountsReorderedPackets) {
  static lidarwx_sensor_t sensor;
  ASSERT_EQ(lidarwx_sensor_init(&sensor), LIDARWX_OK);
  EXPECT_EQ(lidarwx_sensor_set_reorder_depth(&sensor, LIDARWX_MAX_REORDER_DEPTH + 1U),
            LIDARWX_INVALID_ARGUMENT);
  ASSERT_EQ(lidarwx_sensor_set_reorder_depth(&sensor, 2U), LIDARWX_OK);
  std::vector<Packet> late = recording();
  std::swap(late[100], late[101]);
  unsigned frames = 0;
  for (const Packet& pk : late) {
    frames += lidarwx_sensor_feed(&sensor, pk.data(), pk.size(), LIDARWX_NO_HOST_TIME);
  }
  for (unsigned n = lidarwx_sensor_flush(&sensor); n > 0U; n = lidarwx_sensor_flush(&sensor)) {
    frames += n;
  }
  lidarwx_counters_t c{};
  ASSERT_EQ(lidarwx_sensor_counters(&sensor, &c), LIDARWX_OK);
  EXPECT_EQ(c.reordered_packets, 1U);
  EXPECT_EQ(c.missing_packets, 0U);
  EXPECT_EQ(c.data_packets, 400U);
  EXPECT_EQ(frames, c.frames);
}

TEST(PacketClassification, A512ByteDatagramIsAPositionPacketOnlyIfItsLayoutChecksOut) {
  SensorPipeline& p = fresh(config_with_window(0));
  std::vector<std::uint8_t> position(vlp16::kPositionPacketSize, 0);
  vlp16::write_u32(&position[vlp16::kPositionTimestampOffset], 1234567U);
  position[vlp16::kPositionPpsOffset] = 2;  // PPS locked
  const char nmea[] = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n";
  std::memcpy(&position[vlp16::kPositionNmeaOffset], nmea, sizeof nmea - 1);
  EXPECT_EQ(p.process_datagram(position.data(), position.size(), kNoHostTime).check,
            vlp16::PacketCheck::ok);
  std::vector<std::uint8_t> junk(vlp16::kPositionPacketSize, 0xFF);
  std::vector<std::uint8_t> bad_pps = position;
  bad_pps[vlp16::kPositionPpsOffset] = 7;
  std::vector<std::uint8_t> bad_nmea = position;
  bad_nmea[vlp16::kPositionNmeaOffset] = 'x';
  for (const auto* d : {&junk, &bad_pps, &bad_nmea}) {
    const DatagramOutcome o = p.process_datagram(d->data(), d->size(), kNoHostTime);
    EXPECT_EQ(o.check, vlp16::PacketCheck::bad_position_packet);
    EXPECT_FALSE(o.arrived);
  }
  EXPECT_EQ(p.counters().position_packets, 1U);
  EXPECT_EQ(p.counters().bad_position_packet, 3U);
  EXPECT_EQ(p.counters().wrong_size, 0U);
}

TEST(PacketClassification, UnknownProductBytesAreCountedAndStillDecodedAsTheSensorTimingShows) {
  for (const std::uint8_t product : {std::uint8_t{0x00}, std::uint8_t{0xFF}}) {
    for (const SensorModel configured : {SensorModel::unknown, SensorModel::vlp16}) {
      PipelineConfig c;
      c.sensor = configured;
      SensorPipeline& p = fresh(c);
      std::vector<Packet> packets = recording();
      for (Packet& pk : packets) {
        pk[vlp16::kProductOffset] = product;
      }
      const auto out = test::run_packets(p, packets);
      EXPECT_EQ(p.counters().unknown_product, 400U);
      EXPECT_EQ(p.sensor(), SensorModel::vlp16);
      // Auto-detection times three packet pairs: three packets wait; a configured sensor none.
      EXPECT_EQ(p.counters().data_packets, configured == SensorModel::vlp16 ? 400U : 397U);
      EXPECT_GE(complete_frames(out.frames), 3U);
    }
  }
  SensorPipeline& known = fresh(config_with_window(0));
  (void)test::run_packets(known, recording());  // product byte 0x22
  EXPECT_EQ(known.counters().unknown_product, 0U);
}

// The device task: a looped replay with a late packet keeps the sensor alive (no
// SensorTimeout while data arrives), stays Valid, keeps classifying, and diagnostics
// page 5 carries the resyncs and the reordered packet.
// Packets [first cut packet, last cut packet): whole revolutions, so a loop's seam is at
// the cut.
std::vector<Packet> whole_revolutions() {
  SensorPipeline& p = fresh(config_with_window(0));
  std::vector<std::size_t> cut_packets;
  for (std::size_t i = 0; i < recording().size(); ++i) {
    const DatagramOutcome o =
        p.process_datagram(recording()[i].data(), recording()[i].size(), kNoHostTime);
    if (o.frames_completed > 0U && p.completed_frame(0).info.ended_at_cut) {
      cut_packets.push_back(i);
    }
  }
  EXPECT_GE(cut_packets.size(), 3U);
  return {recording().begin() + static_cast<std::ptrdiff_t>(cut_packets.front()),
          recording().begin() + static_cast<std::ptrdiff_t>(cut_packets.back())};
}

TEST(TimelineSeam, ALoopSeamAtTheCutCostsOneCompleteFrame) {
  const std::vector<Packet> pass = whole_revolutions();
  const std::int64_t pass_us = std::int64_t{stamp(pass.back())} - stamp(pass.front()) +
                               std::int64_t{stamp(pass[1])} - stamp(pass[0]);
  std::vector<Packet> looped;
  std::vector<Packet> continuous;  // the same payloads with stamps that go on
  for (int k = 0; k < 3; ++k) {
    looped.insert(looped.end(), pass.begin(), pass.end());
    const std::vector<Packet> shifted = with_jump(pass, 0, k * pass_us);
    continuous.insert(continuous.end(), shifted.begin(), shifted.end());
  }
  SensorPipeline& ideal = fresh(config_with_window(0));
  const std::size_t want = complete_frames(test::run_packets(ideal, continuous).frames);
  EXPECT_EQ(ideal.counters().timeline_resyncs, 0U);
  SensorPipeline& p = fresh(config_with_window(0));
  const auto out = test::run_packets(p, looped).frames;
  EXPECT_EQ(p.counters().timeline_resyncs, 2U);
  // At most one frame per seam (the goal of issue 13): the new timeline's first
  // revolution lacks the skipped candidates.
  EXPECT_GE(complete_frames(out) + 2U, want);
  EXPECT_GE(want, 3U * (complete_frames(test::run_packets(fresh(config_with_window(0)), pass)
                                            .frames)));
  for (const FrameResult& f : out) {
    EXPECT_FALSE(f.info.complete && f.info.spans_timelines) << "frame " << f.info.index;
  }
}

TEST(ReorderWindow, HeldPacketsAreReleasedByReceiveTimeWithoutNewerPackets) {
  // The stream stops right after the packet that closes frame 2: without release_held()
  // the frame would wait in the window for packets that never come.
  SensorPipeline& probe = fresh(config_with_window(0));
  std::size_t cut_packet = 0;
  int cuts = 0;
  for (std::size_t i = 0; i < recording().size() && cuts < 2; ++i) {
    const DatagramOutcome o =
        probe.process_datagram(recording()[i].data(), recording()[i].size(), kNoHostTime);
    if (o.frames_completed > 0U) {
      cut_packet = i;
      ++cuts;
    }
  }
  ASSERT_EQ(cuts, 2);
  const FrameResult expected = probe.completed_frame(0);
  SensorPipeline& p = fresh(config_with_window(2));
  constexpr std::int64_t kPeriodUs = 1327;
  std::uint32_t frames = 0;
  for (std::size_t i = 0; i <= cut_packet; ++i) {
    const DatagramOutcome o = p.process_datagram(recording()[i].data(), recording()[i].size(),
                                                 static_cast<std::int64_t>(i) * kPeriodUs);
    frames += o.frames_completed;
  }
  EXPECT_EQ(frames, 1U);  // the cut packet is held
  const std::int64_t last_received = static_cast<std::int64_t>(cut_packet) * kPeriodUs;
  EXPECT_EQ(p.release_held(last_received - kPeriodUs), 0U);  // not received before that
  std::uint8_t n = p.release_held(last_received + 1);
  ASSERT_EQ(n, 1U);
  EXPECT_EQ(p.completed_frame(0).info.index, expected.info.index);
  EXPECT_EQ(p.completed_frame(0).info.packets, expected.info.packets);
  EXPECT_EQ(std::memcmp(p.completed_frame(0).features.value.data(),
                        expected.features.value.data(), sizeof(double) * kFeatureCount),
            0);
  EXPECT_EQ(p.release_held(last_received + 1), 0U);  // nothing held any more
  SensorPipeline& none = fresh(config_with_window(0));
  EXPECT_EQ(none.release_held(INT64_MAX), 0U);
}

TEST(ReorderWindow, TheTaskReleasesHeldPacketsWhenTheStreamPauses) {
  // A pause after the packet that closes a frame: the task classifies that frame within
  // reorder_hold_us, not when the sensor comes back.
  SensorPipeline& probe = fresh(config_with_window(0));
  std::size_t cut_packet = 0;
  for (std::size_t i = 0; i < recording().size(); ++i) {
    if (probe.process_datagram(recording()[i].data(), recording()[i].size(), kNoHostTime)
            .frames_completed > 0U &&
        probe.completed_frame(0).info.complete) {
      cut_packet = i;
      break;
    }
  }
  ASSERT_GT(cut_packet, 0U);
  std::vector<Packet> packets(recording().begin(),
                              recording().begin() + static_cast<std::ptrdiff_t>(cut_packet) + 1);
  std::vector<MonotonicUs> times;
  constexpr MonotonicUs kStart = 1000000;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    times.push_back(test::packet_receive_time(kStart, i));
  }
  test::VectorSource source(&packets, &times);
  test::RecordingSink sink;
  static CyclicTask task;
  CyclicTaskConfig config;
  config.pipeline.sensor = SensorModel::vlp16;
  ASSERT_EQ(config.pipeline.reorder_depth, kDeviceReorderDepth);
  ASSERT_EQ(task.configure(config), Status::ok);
  std::uint32_t frames = 0;
  MonotonicUs now = kStart;
  for (; now <= times.back(); now += 1000) {
    source.set_now(now);
    sink.set_now(now);
    frames += task.step(now, source, sink).frames_completed;
  }
  const std::uint32_t at_last_packet = frames;
  for (; now <= times.back() + config.reorder_hold_us + 1000; now += 1000) {
    source.set_now(now);
    sink.set_now(now);
    frames += task.step(now, source, sink).frames_completed;
  }
  EXPECT_EQ(frames, at_last_packet + 1U);  // the held cut packet closed its frame
  CyclicTaskConfig bad = config;
  bad.reorder_hold_us = -1;
  EXPECT_EQ(validate(bad), Status::invalid_argument);
}

TEST(TimelineInCyclicTask, ALoopedReplayStaysValidAndPage5ReportsResyncsAndReorders) {
  // 16 revolutions of a clear scene (15 m, clear for one_feature_model()) per pass: the
  // quality window (8 frames) then sees one incomplete frame per loop. (The 5 revolutions
  // of the einride recording would put 2 loops in one window: DegradedInput, rightly.)
  test::StreamSpec spec;
  const std::vector<Packet> pass_packets =
      test::make_stream(spec, 1200, test::uniform_filler(spec.mode, {7500, 50}, {7500, 50}));
  std::vector<Packet> packets;
  std::vector<MonotonicUs> times;
  constexpr MonotonicUs kStart = 5000000;
  for (int pass = 0; pass < 3; ++pass) {
    packets.insert(packets.end(), pass_packets.begin(), pass_packets.end());
  }
  std::swap(packets[100], packets[101]);
  for (std::size_t i = 0; i < packets.size(); ++i) {
    times.push_back(test::packet_receive_time(kStart, i));
  }
  test::VectorSource source(&packets, &times);
  test::RecordingSink sink;
  static CyclicTask task;
  CyclicTaskConfig config;  // the device default: reorder window of kDeviceReorderDepth
  config.pipeline.sensor = SensorModel::vlp16;
  const ModelImage model = test::one_feature_model();
  ASSERT_EQ(task.configure(config, &model), Status::ok);
  std::vector<std::uint32_t> classified_at_pass_end;
  int timeout_steps = 0;
  int degraded_after_valid = 0;
  bool was_valid = false;
  // On past the last packet, so that a faults page goes out after the second resync.
  for (MonotonicUs now = kStart; now <= times.back() + 700000; now += 10000) {
    source.set_now(now);
    sink.set_now(now);
    (void)task.step(now, source, sink);
    if (now <= times.back() && task.status().state == SystemState::sensor_timeout) {
      ++timeout_steps;  // while packets keep coming
    }
    was_valid = was_valid || task.status().state == SystemState::valid;
    if (now <= times.back() && was_valid && task.status().state != SystemState::valid) {
      ++degraded_after_valid;  // a loop costs one incomplete frame: not DegradedInput
    }
    while (classified_at_pass_end.size() < source.consumed() / pass_packets.size()) {
      classified_at_pass_end.push_back(task.counters().frames_classified);
    }
  }
  EXPECT_EQ(timeout_steps, 0);
  EXPECT_TRUE(was_valid);
  EXPECT_EQ(degraded_after_valid, 0);
  ASSERT_EQ(classified_at_pass_end.size(), 3U);
  EXPECT_GE(classified_at_pass_end[1] - classified_at_pass_end[0], 14U);  // pass 2
  EXPECT_GE(classified_at_pass_end[2] - classified_at_pass_end[1], 14U);  // pass 3
  EXPECT_EQ(task.decode_counters().timeline_resyncs, 2U);
  EXPECT_EQ(task.decode_counters().reordered_packets, 1U);
  DiagnosticCounters sent;
  bool saw_faults_page = false;
  for (const test::SentFrame& f : sink.queued) {
    DiagPage page;
    if (f.frame.id == config.can.diagnostics_id &&
        unpack_diagnostics(f.frame, config.can, page, sent) && page == DiagPage::faults) {
      saw_faults_page = true;
    }
  }
  ASSERT_TRUE(saw_faults_page);
  EXPECT_EQ(sent.timeline_resyncs, 2U);
  EXPECT_EQ(sent.reordered_packets, 1U);
}

}  // namespace
}  // namespace lidarwx
