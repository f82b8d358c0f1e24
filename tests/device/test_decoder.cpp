// Decoding of hand-built VLP-16 data packets: coordinates (REP-103, vertical offsets),
// azimuth interpolation and its wrap, zero and maximal distances, and the dual-return rule
// of docs/dual-return.md. Every decoded point is also compared with the independent
// double-precision reference decoder (tests/device/support/reference_decoder.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "lidarwx/point_buffer.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/time_resolution.hpp"
#include "lidarwx/vlp16_decoder.hpp"
#include "lidarwx/vlp16_encoder.hpp"
#include "support/packet_builder.hpp"
#include "support/reference_decoder.hpp"

namespace lidarwx {
namespace {

using test::Packet;
using vlp16::Echo;
using vlp16::ReturnMode;
using vlp16::ReturnModeSetting;

// Library points are whole millimetres (rounding: <= 0.5 mm) computed with Q1.30 sine
// tables and a 2^-15 truncation of the horizontal range (together < 0.001 mm at the
// maximal range of 131 m). 1 mm per coordinate bounds both with margin, and is still far
// below the 2 mm distance resolution, so a wrong angle, sign or offset cannot hide in it.
constexpr double kToleranceMm = 1.0;

constexpr std::uint8_t kVlp16Product = static_cast<std::uint8_t>(vlp16::ProductId::vlp16);

std::uint16_t raw(int value) { return static_cast<std::uint16_t>(value); }
std::uint8_t byte(int value) { return static_cast<std::uint8_t>(value); }

// A packet whose groups (blocks, or block pairs in dual mode) start at `first_azimuth`
// and advance by `step`, wrapping at 36000. All records are zero (no return).
Packet make_packet(ReturnMode mode, int first_azimuth, int step,
                   std::uint32_t timestamp_us = 1000) {
  Packet p{};
  vlp16::init_data_packet(p.data(), mode, kVlp16Product, timestamp_us);
  const std::size_t groups = mode == ReturnMode::dual ? 6 : 12;
  for (std::size_t g = 0; g < groups; ++g) {
    vlp16::set_group_azimuth(p.data(), mode, g,
                             raw((first_azimuth + step * static_cast<int>(g)) % 36000));
  }
  return p;
}

// Decodes one packet through the pipeline, collecting every return as a Point.
std::vector<Point> decode(const Packet& packet, SensorModel sensor = SensorModel::vlp16,
                          ReturnModeSetting setting = ReturnModeSetting::from_packet) {
  SensorPipeline pipeline;
  PipelineConfig config;
  config.sensor = sensor;
  config.return_mode = setting;
  EXPECT_EQ(pipeline.configure(config), Status::ok);
  PointBuffer<vlp16::kMaxReturnsPerPacket> buffer;
  const DatagramOutcome outcome =
      pipeline.process_datagram(packet.data(), packet.size(), kNoHostTime, &buffer);
  EXPECT_EQ(outcome.check, vlp16::PacketCheck::ok) << vlp16::to_string(outcome.check);
  EXPECT_TRUE(outcome.decoded);
  EXPECT_EQ(pipeline.counters().points_refused, 0U);
  return std::vector<Point>(buffer.begin(), buffer.end());
}

// Every point equal to the reference's in laser, echo, intensity, range, azimuth and
// elevation, and within kToleranceMm in x, y and z.
void expect_agrees_with_reference(const std::vector<Point>& points, const Packet& packet,
                                  const double* elevation_deg = test::kReferenceVlp16Elevation) {
  const std::vector<test::ReferencePoint> ref =
      test::reference_decode(packet.data(), packet.size(), elevation_deg);
  ASSERT_EQ(points.size(), ref.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    const test::ReferencePoint& r = ref[i];
    SCOPED_TRACE(testing::Message() << "point " << i << " laser " << r.laser << " echo " << r.echo
                                    << " azimuth " << r.azimuth_deg);
    EXPECT_EQ(p.laser, r.laser);
    EXPECT_EQ(p.echo, r.echo);
    EXPECT_EQ(p.intensity, r.intensity);
    EXPECT_EQ(static_cast<double>(p.distance_mm), std::round(r.distance * 1000.0));
    EXPECT_EQ(static_cast<double>(p.azimuth_cdeg), std::round(r.azimuth_deg * 100.0));
    EXPECT_NEAR(static_cast<double>(p.elevation_cdeg), r.elevation_deg * 100.0, 0.5);
    EXPECT_NEAR(static_cast<double>(p.x_mm), r.x * 1000.0, kToleranceMm);
    EXPECT_NEAR(static_cast<double>(p.y_mm), r.y * 1000.0, kToleranceMm);
    EXPECT_NEAR(static_cast<double>(p.z_mm), r.z * 1000.0, kToleranceMm);
  }
}

// Records what walk_returns() visits, in order.
struct RecordingVisitor {
  struct Return {
    std::uint32_t record;
    std::uint16_t distance_raw;
    std::uint8_t intensity;
    std::uint8_t echo;
  };
  std::vector<std::uint16_t> group_azimuths;
  std::vector<std::uint16_t> group_steps;
  std::vector<std::uint16_t> sequence_azimuths;
  std::vector<Return> returns;

  void begin_group(std::uint16_t azimuth, std::uint16_t step) {
    group_azimuths.push_back(azimuth);
    group_steps.push_back(step);
  }
  void begin_sequence(std::uint16_t azimuth) { sequence_azimuths.push_back(azimuth); }
  void on_return(std::uint32_t record, std::uint16_t distance_raw, std::uint8_t intensity,
                 std::uint8_t echo) {
    returns.push_back({record, distance_raw, intensity, echo});
  }
};

RecordingVisitor walk(const Packet& packet) {
  vlp16::PacketLayout layout{};
  EXPECT_EQ(vlp16::check_data_packet(packet.data(), packet.size(), ReturnModeSetting::from_packet,
                                     200, layout),
            vlp16::PacketCheck::ok);
  RecordingVisitor visitor;
  vlp16::walk_returns(packet.data(), layout, visitor);
  return visitor;
}

// ---- coordinates --------------------------------------------------------------------------

struct CoordinateCase {
  std::uint32_t laser;
  std::uint16_t azimuth_cdeg;
  std::int32_t x_mm, y_mm, z_mm;
};

// 10 m along each beam. Expected values: d cos(el) cos(az), -d cos(el) sin(az),
// d sin(el) + offset, rounded (e.g. laser 0: 10 m * sin(-15 deg) = -2588.19 mm, + 11.2 mm).
TEST(MakePoint, FollowsRep103WithClockwiseAzimuthAndManualVerticalOffsets) {
  const CoordinateCase cases[] = {
      {1, 0, 9998, 0, 174},       {1, 9000, 0, -9998, 174},    {1, 18000, -9998, 0, 174},
      {1, 27000, 0, 9998, 174},   {1, 4500, 7070, -7070, 174}, {0, 0, 9659, 0, -2577},
      {0, 9000, 0, -9659, -2577}, {15, 0, 9659, 0, 2577},      {15, 27000, 0, 9659, 2577},
  };
  for (const CoordinateCase& c : cases) {
    SCOPED_TRACE(testing::Message() << "laser " << c.laser << " azimuth " << c.azimuth_cdeg);
    const Point p = vlp16::make_point(kVlp16Geometry, c.laser, 5000, 77, c.azimuth_cdeg, kEcho1);
    EXPECT_EQ(p.x_mm, c.x_mm);
    EXPECT_EQ(p.y_mm, c.y_mm);
    EXPECT_EQ(p.z_mm, c.z_mm);
    EXPECT_EQ(p.distance_mm, 10000U);
    EXPECT_EQ(p.azimuth_cdeg, c.azimuth_cdeg);
    EXPECT_EQ(p.laser, c.laser);
    EXPECT_EQ(p.intensity, 77);
    EXPECT_EQ(p.echo, kEcho1);
  }
}

TEST(MakePoint, ElevationTableIsInPacketOrder) {
  const std::int16_t expected[16] = {-1500, 100, -1300, 300,  -1100, 500,  -900, 700,
                                     -700,  900, -500,  1100, -300,  1300, -100, 1500};
  for (std::uint32_t laser = 0; laser < 16; ++laser) {
    const Point p = vlp16::make_point(kVlp16Geometry, laser, 1000, 0, 0, kEcho1);
    EXPECT_EQ(p.elevation_cdeg, expected[laser]) << "laser " << laser;
  }
}

// ---- single-return modes ------------------------------------------------------------------

class SingleModeDecoding : public testing::TestWithParam<ReturnMode> {};

TEST_P(SingleModeDecoding, EveryNonZeroRecordIsOneEcho1PointInFiringOrder) {
  const ReturnMode mode = GetParam();
  Packet p = make_packet(mode, 12000, 20);
  std::size_t expected = 0;
  for (std::size_t b = 0; b < 12; ++b) {
    for (std::size_t k = 0; k < 32; ++k) {
      if ((b + k) % 3 == 0) {
        continue;  // no return
      }
      vlp16::set_single_return(p.data(), b, k,
                               Echo{raw(1000 + static_cast<int>(97 * b + 13 * k)),
                                    byte(static_cast<int>(b * 32 + k) % 256)});
      ++expected;
    }
  }
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), expected);
  std::size_t i = 0;
  for (std::size_t b = 0; b < 12; ++b) {
    for (std::size_t k = 0; k < 32; ++k) {
      if ((b + k) % 3 == 0) {
        continue;
      }
      EXPECT_EQ(points[i].echo, kEcho1);
      EXPECT_EQ(points[i].laser, k % 16);
      EXPECT_EQ(points[i].distance_mm, 2U * (1000U + 97U * b + 13U * k));
      ++i;
    }
  }
  expect_agrees_with_reference(points, p);
}

TEST_P(SingleModeDecoding, ZeroDistanceIsNoReturnEvenWithIntensity) {
  Packet p = make_packet(GetParam(), 0, 20);
  // A zero distance with a non-zero reflectivity byte, written around the encoder (which
  // would clear the byte): still no return.
  std::uint8_t* rec = p.data() + 3 * vlp16::kBlockSize + 4 + 5 * vlp16::kRecordSize;
  rec[2] = 200;
  EXPECT_TRUE(decode(p).empty());
  vlp16::set_single_return(p.data(), 3, 6, Echo{1, 9});  // 2 mm: the smallest range
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 1U);
  EXPECT_EQ(points[0].distance_mm, 2U);
  EXPECT_EQ(points[0].laser, 6);
  expect_agrees_with_reference(points, p);
}

TEST_P(SingleModeDecoding, MaximumRawDistance65535Is131070mm) {
  Packet p = make_packet(GetParam(), 0, 20);
  for (std::size_t k = 0; k < 32; ++k) {
    vlp16::set_single_return(p.data(), 0, k, Echo{65535, 255});
  }
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 32U);
  for (const Point& pt : points) {
    EXPECT_EQ(pt.distance_mm, 131070U);
  }
  // Laser 0 (-15 deg) at azimuth 0: x = 131070 cos 15 = 126603.9, z = -33923.4 + 11.2.
  EXPECT_EQ(points[0].x_mm, 126604);
  EXPECT_EQ(points[0].y_mm, 0);
  EXPECT_EQ(points[0].z_mm, -33912);
  expect_agrees_with_reference(points, p);
}

INSTANTIATE_TEST_SUITE_P(StrongestAndLast, SingleModeDecoding,
                         testing::Values(ReturnMode::strongest, ReturnMode::last),
                         [](const testing::TestParamInfo<ReturnMode>& param_info) {
                           return param_info.param == ReturnMode::strongest
                                      ? std::string("strongest")
                                      : std::string("last");
                         });

// ---- azimuth interpolation ----------------------------------------------------------------

TEST(AzimuthInterpolation, RecordOffsetIsStepTimesFiringSlotOver48Rounded) {
  // step 20: slot 1 -> 0.42 -> 0, slot 2 -> 0.83 -> 1, slot 15 -> 6.25 -> 6,
  // record 16 (slot 24) -> 10, record 17 (slot 25) -> 10.42 -> 10, record 31 (slot 39) -> 16.25.
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 20, 0), 1000);
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 20, 1), 1000);
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 20, 2), 1001);
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 20, 15), 1006);
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 20, 16), 1010);
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 20, 17), 1010);
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 20, 31), 1016);
  // Exact halves round up: step 2, slot 12 -> 0.5 -> 1; step 3, slot 8 -> 0.5 -> 1.
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 2, 12), 1001);
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 3, 8), 1001);
  EXPECT_EQ(vlp16::interpolate_azimuth(1000, 0, 31), 1000);
  EXPECT_EQ(vlp16::firing_slot(15), 15U);
  EXPECT_EQ(vlp16::firing_slot(16), 24U);
  EXPECT_EQ(vlp16::firing_slot(31), 39U);
}

TEST(AzimuthInterpolation, WrapsToZeroAfterRounding) {
  // 35999 + 0.5 rounds to 36000, which must come out as 0, never as 36000.
  EXPECT_EQ(vlp16::interpolate_azimuth(35999, 2, 12), 0);
  EXPECT_EQ(vlp16::interpolate_azimuth(35999, 2, 11), 35999);  // 0.458 rounds down
  EXPECT_EQ(vlp16::interpolate_azimuth(35990, 20, 16), 0);
  EXPECT_EQ(vlp16::interpolate_azimuth(35990, 20, 31), 6);
  EXPECT_EQ(vlp16::interpolate_azimuth(35990, 200, 31), 153);  // 162.5 rounds up
}

TEST(Decoder, PointsPastTheWrapHaveSmallAzimuthsAndPointForward) {
  // Block 0 at 359.90 deg, step 20: its second sequence starts at 360.00 = 0.
  Packet p = make_packet(ReturnMode::strongest, 35990, 20);
  for (std::size_t b = 0; b < 2; ++b) {
    for (std::size_t k = 0; k < 32; ++k) {
      vlp16::set_single_return(p.data(), b, k, Echo{5000, 50});
    }
  }
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 64U);
  for (std::size_t i = 0; i < 64; ++i) {
    EXPECT_LT(points[i].azimuth_cdeg, 36000);
    if (i < 16) {
      EXPECT_GE(points[i].azimuth_cdeg, 35990) << i;
    } else {
      EXPECT_LE(points[i].azimuth_cdeg, 40) << i;  // block 0 sequence 1 and block 1 (at 10)
    }
  }
  EXPECT_EQ(points[16].azimuth_cdeg, 0);
  EXPECT_EQ(points[16].y_mm, 0);  // exactly forward: sin(0) = 0
  EXPECT_GT(points[16].x_mm, 9000);
  EXPECT_EQ(points[31].azimuth_cdeg, 6);
  EXPECT_EQ(points[32].azimuth_cdeg, 10);
  // Just before the wrap the beam points slightly left (Velodyne azimuth is clockwise).
  EXPECT_GT(points[1].y_mm, 0);
  // Just after it, slightly right.
  EXPECT_LT(points[31].y_mm, 0);
  expect_agrees_with_reference(points, p);
}

TEST(Decoder, LastGroupReusesThePreviousStepInSingleMode) {
  Packet p = make_packet(ReturnMode::strongest, 1000, 20);
  // Block 11 comes 30 after block 10, so blocks 10 and 11 both interpolate with 30.
  vlp16::set_group_azimuth(p.data(), ReturnMode::strongest, 11, 1000 + 20 * 10 + 30);
  vlp16::set_single_return(p.data(), 10, 16, Echo{3000, 1});
  vlp16::set_single_return(p.data(), 11, 16, Echo{3000, 2});
  vlp16::set_single_return(p.data(), 11, 31, Echo{3000, 3});
  const RecordingVisitor v = walk(p);
  ASSERT_EQ(v.group_steps.size(), 12U);
  EXPECT_EQ(v.group_steps[9], 20);
  EXPECT_EQ(v.group_steps[10], 30);
  EXPECT_EQ(v.group_steps[11], 30);
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 3U);
  EXPECT_EQ(points[0].azimuth_cdeg, 1200 + 15);
  EXPECT_EQ(points[1].azimuth_cdeg, 1230 + 15);
  EXPECT_EQ(points[2].azimuth_cdeg, 1230 + 24);  // 30 * 39 / 48 = 24.375
  expect_agrees_with_reference(points, p);
}

TEST(Decoder, WalkVisitsGroupsThenSequencesThenLasers) {
  Packet p = make_packet(ReturnMode::strongest, 500, 40);
  for (std::size_t b = 0; b < 12; ++b) {
    for (std::size_t k = 0; k < 32; ++k) {
      vlp16::set_single_return(p.data(), b, k, Echo{raw(static_cast<int>(100 + b * 32 + k)), 1});
    }
  }
  const RecordingVisitor v = walk(p);
  ASSERT_EQ(v.group_azimuths.size(), 12U);
  ASSERT_EQ(v.sequence_azimuths.size(), 24U);
  ASSERT_EQ(v.returns.size(), 384U);
  for (std::size_t b = 0; b < 12; ++b) {
    EXPECT_EQ(v.group_azimuths[b], 500 + 40 * b);
    EXPECT_EQ(v.sequence_azimuths[2 * b], 500 + 40 * b);
    EXPECT_EQ(v.sequence_azimuths[2 * b + 1], 500 + 40 * b + 20);  // half a block later
  }
  for (std::size_t i = 0; i < 384; ++i) {
    EXPECT_EQ(v.returns[i].record, i % 32);
    EXPECT_EQ(v.returns[i].distance_raw, 100 + i);
  }
}

// ---- dual-return mode ---------------------------------------------------------------------

TEST(DualDecoding, IdenticalPairIsReportedOnceAsEchoBothWithTheOddBlockIntensity) {
  Packet p = make_packet(ReturnMode::dual, 2000, 40);
  vlp16::set_dual_pair(p.data(), 0, 3, /*strongest (odd)=*/Echo{3000, 90},
                       /*last (even)=*/Echo{3000, 40});
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 1U);
  EXPECT_EQ(points[0].echo, kEchoBoth);
  EXPECT_EQ(points[0].intensity, 90);
  EXPECT_EQ(points[0].distance_mm, 6000U);
  EXPECT_EQ(points[0].laser, 3);
  expect_agrees_with_reference(points, p);
}

TEST(DualDecoding, DistinctPairGivesEcho1FromTheOddBlockThenEcho2FromTheEvenBlock) {
  Packet p = make_packet(ReturnMode::dual, 2000, 40);
  vlp16::set_dual_pair(p.data(), 2, 20, Echo{1000, 200}, Echo{4000, 30});
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 2U);
  EXPECT_EQ(points[0].echo, kEcho1);
  EXPECT_EQ(points[0].distance_mm, 2000U);
  EXPECT_EQ(points[0].intensity, 200);
  EXPECT_EQ(points[1].echo, kEcho2);
  EXPECT_EQ(points[1].distance_mm, 8000U);
  EXPECT_EQ(points[1].intensity, 30);
  // Same beam, same firing: same laser and azimuth.
  EXPECT_EQ(points[0].laser, 4);
  EXPECT_EQ(points[1].laser, 4);
  EXPECT_EQ(points[0].azimuth_cdeg, points[1].azimuth_cdeg);
  expect_agrees_with_reference(points, p);
}

TEST(DualDecoding, StrongestFartherThanLastIsStillEcho1AndEcho2ByBlock) {
  // Not physical (the last echo is the farthest), but the blocks decide, not the ranges.
  Packet p = make_packet(ReturnMode::dual, 2000, 40);
  vlp16::set_dual_pair(p.data(), 1, 0, Echo{5000, 10}, Echo{1000, 20});
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 2U);
  EXPECT_EQ(points[0].echo, kEcho1);
  EXPECT_EQ(points[0].distance_mm, 10000U);
  EXPECT_EQ(points[1].echo, kEcho2);
  EXPECT_EQ(points[1].distance_mm, 2000U);
  expect_agrees_with_reference(points, p);
}

TEST(DualDecoding, OneSideZeroReportsTheOtherAloneWithItsOwnEchoNumber) {
  Packet p = make_packet(ReturnMode::dual, 2000, 40);
  vlp16::set_dual_pair(p.data(), 0, 1, Echo{}, Echo{2500, 60});  // only the last
  vlp16::set_dual_pair(p.data(), 0, 2, Echo{2600, 70}, Echo{});  // only the strongest
  vlp16::set_dual_pair(p.data(), 0, 3, Echo{}, Echo{});          // nothing
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 2U);
  EXPECT_EQ(points[0].laser, 1);
  EXPECT_EQ(points[0].echo, kEcho2);
  EXPECT_EQ(points[0].distance_mm, 5000U);
  EXPECT_EQ(points[0].intensity, 60);
  EXPECT_EQ(points[1].laser, 2);
  EXPECT_EQ(points[1].echo, kEcho1);
  EXPECT_EQ(points[1].distance_mm, 5200U);
  EXPECT_EQ(points[1].intensity, 70);
  expect_agrees_with_reference(points, p);
}

TEST(DualDecoding, ZeroPairWithIntensityBytesIsNoReturn) {
  Packet p = make_packet(ReturnMode::dual, 2000, 40);
  p[0 * vlp16::kBlockSize + 4 + 2] = 33;  // record 0 of the even block: distance 0
  p[1 * vlp16::kBlockSize + 4 + 2] = 44;  // record 0 of the odd block: distance 0
  EXPECT_TRUE(decode(p).empty());
}

TEST(DualDecoding, InterpolationStepIsToTheNextPairNotTheNextBlock) {
  Packet p = make_packet(ReturnMode::dual, 2000, 40);
  for (std::size_t k = 0; k < 32; ++k) {
    vlp16::set_dual_pair(p.data(), 0, k, Echo{1000, 5}, Echo{3000, 6});
  }
  const RecordingVisitor v = walk(p);
  ASSERT_EQ(v.group_azimuths.size(), 6U);
  for (std::size_t g = 0; g < 6; ++g) {
    EXPECT_EQ(v.group_azimuths[g], 2000 + 40 * g);
    EXPECT_EQ(v.group_steps[g], 40);  // a step of 0 (block + 1) would freeze the azimuth
  }
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 64U);
  // Record 16 starts the second sequence, half a pair later: 2000 + 20; record 31: +32.5 -> 33.
  EXPECT_EQ(points[2 * 16].azimuth_cdeg, 2020);
  EXPECT_EQ(points[2 * 16 + 1].azimuth_cdeg, 2020);
  EXPECT_EQ(points[2 * 31].azimuth_cdeg, 2033);
  expect_agrees_with_reference(points, p);
}

TEST(DualDecoding, LastPairReusesThePreviousStep) {
  Packet p = make_packet(ReturnMode::dual, 2000, 40);
  vlp16::set_group_azimuth(p.data(), ReturnMode::dual, 5, 2000 + 4 * 40 + 60);
  vlp16::set_dual_pair(p.data(), 5, 16, Echo{1000, 5}, Echo{1000, 5});
  const RecordingVisitor v = walk(p);
  ASSERT_EQ(v.group_steps.size(), 6U);
  EXPECT_EQ(v.group_steps[3], 40);
  EXPECT_EQ(v.group_steps[4], 60);
  EXPECT_EQ(v.group_steps[5], 60);
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 1U);
  EXPECT_EQ(points[0].azimuth_cdeg, 2220 + 30);
  expect_agrees_with_reference(points, p);
}

TEST(DualDecoding, AzimuthWrapInsideAPair) {
  // Pairs at 359.55, 359.85, 0.15 ...: the second sequence of pair 1 lands on 360.00 = 0.
  Packet p = make_packet(ReturnMode::dual, 35955, 30);
  for (std::size_t g = 0; g < 3; ++g) {
    for (std::size_t k = 0; k < 32; ++k) {
      vlp16::set_dual_pair(p.data(), g, k, Echo{2000, 100},
                           Echo{raw(2000 + static_cast<int>(k)), 50});
    }
  }
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), 3U * (32U * 2U - 1U));  // record 0 of each pair is identical
  for (const Point& pt : points) {
    EXPECT_LT(pt.azimuth_cdeg, 36000);
  }
  // Pair 1, record 16 (first point of its second sequence).
  const std::size_t first_of_pair1_seq1 = (32 * 2 - 1) + (2 * 16 - 1);
  EXPECT_EQ(points[first_of_pair1_seq1].laser, 0);
  EXPECT_EQ(points[first_of_pair1_seq1].azimuth_cdeg, 0);
  EXPECT_EQ(points[first_of_pair1_seq1 + 1].azimuth_cdeg, 0);
  expect_agrees_with_reference(points, p);
}

TEST(DualDecoding, WalkReportsEcho1BeforeEcho2WithinARecord) {
  Packet p = make_packet(ReturnMode::dual, 100, 40);
  vlp16::set_dual_pair(p.data(), 4, 7, Echo{800, 9}, Echo{900, 8});
  const RecordingVisitor v = walk(p);
  ASSERT_EQ(v.returns.size(), 2U);
  EXPECT_EQ(v.returns[0].record, 7U);
  EXPECT_EQ(v.returns[0].echo, kEcho1);
  EXPECT_EQ(v.returns[0].distance_raw, 800);
  EXPECT_EQ(v.returns[1].record, 7U);
  EXPECT_EQ(v.returns[1].echo, kEcho2);
  EXPECT_EQ(v.returns[1].distance_raw, 900);
  ASSERT_EQ(v.sequence_azimuths.size(), 12U);
  EXPECT_EQ(v.sequence_azimuths[8], 260);
  EXPECT_EQ(v.sequence_azimuths[9], 280);
}

// ---- many packets against the reference ---------------------------------------------------

class RandomPacketAgreement : public testing::TestWithParam<ReturnMode> {};

// Random ranges (including 0 and 65535), intensities and azimuths (including the wrap);
// in dual mode a third of the pairs identical, some half empty.
TEST_P(RandomPacketAgreement, EveryPointMatchesTheReference) {
  const ReturnMode mode = GetParam();
  std::mt19937 rng(20240601U + static_cast<unsigned>(mode));
  std::uniform_int_distribution<int> distance(0, 65535);
  std::uniform_int_distribution<int> intensity(0, 255);
  std::uniform_int_distribution<int> azimuth(0, 35999);
  std::uniform_int_distribution<int> step(0, 200);
  std::uniform_int_distribution<int> kind(0, 5);
  std::size_t compared = 0;
  for (int n = 0; n < 200; ++n) {
    const int first = n % 10 == 0 ? 35990 - n / 10 : azimuth(rng);
    Packet p = make_packet(mode, first, step(rng), static_cast<std::uint32_t>(1000 + n));
    const std::size_t groups = mode == ReturnMode::dual ? 6 : 12;
    for (std::size_t g = 0; g < groups; ++g) {
      for (std::size_t k = 0; k < 32; ++k) {
        const int what = kind(rng);
        const Echo a{raw(what == 0 ? 0 : what == 1 ? 65535 : distance(rng)), byte(intensity(rng))};
        if (mode != ReturnMode::dual) {
          vlp16::set_single_return(p.data(), g, k, a);
          continue;
        }
        const Echo b{raw(what == 2 ? 0 : distance(rng)), byte(intensity(rng))};
        const Echo same{a.distance_raw, byte(intensity(rng))};  // equal range, other intensity
        vlp16::set_dual_pair(p.data(), g, k, a, what >= 4 ? same : b);
      }
    }
    const std::vector<Point> points = decode(p);
    SCOPED_TRACE(testing::Message() << "packet " << n);
    expect_agrees_with_reference(points, p);
    compared += points.size();
  }
  // Single modes: 12 x 32 records, 5/6 non-zero; dual: 6 x 32 records, mostly two points.
  EXPECT_GT(compared, mode == ReturnMode::dual ? 200U * 220U : 200U * 300U);
}

INSTANTIATE_TEST_SUITE_P(AllModes, RandomPacketAgreement,
                         testing::Values(ReturnMode::strongest, ReturnMode::last, ReturnMode::dual),
                         [](const testing::TestParamInfo<ReturnMode>& param_info) {
                           switch (param_info.param) {
                             case ReturnMode::strongest:
                               return std::string("strongest");
                             case ReturnMode::last:
                               return std::string("last");
                             case ReturnMode::dual:
                               return std::string("dual");
                           }
                           return std::string("unknown");
                         });

TEST(Decoder, PuckHiResGeometryAgreesWithTheReference) {
  // +-10 deg in 4/3 deg steps, interleaved: even channels from -10 up, odd from +2/3 up.
  double elevation[16];
  for (int k = 0; k < 16; ++k) {
    elevation[k] = (k % 2 == 0 ? -10.0 : 2.0 / 3.0) + (k / 2) * 4.0 / 3.0;
  }
  Packet p = make_packet(ReturnMode::strongest, 30000, 20);
  for (std::size_t k = 0; k < 32; ++k) {
    vlp16::set_single_return(p.data(), 2, k, Echo{raw(20000 + static_cast<int>(k) * 1000), 10});
  }
  const std::vector<Point> points = decode(p, SensorModel::puck_hires);
  ASSERT_EQ(points.size(), 32U);
  EXPECT_EQ(points[0].elevation_cdeg, -1000);
  EXPECT_EQ(points[15].elevation_cdeg, 1000);
  expect_agrees_with_reference(points, p, elevation);
}

}  // namespace
}  // namespace lidarwx
