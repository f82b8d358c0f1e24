// The packet encoder: empty packets, group azimuths, and the rule that turns all echoes
// of one beam into the dual-return block pair (docs/dual-return.md), then round trips
// encode -> decode.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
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

constexpr std::uint8_t kVlp16Product = static_cast<std::uint8_t>(vlp16::ProductId::vlp16);

struct Record {
  std::uint16_t distance_raw;
  std::uint8_t intensity;
};

Record read_record(const Packet& p, std::size_t block, std::size_t record) {
  const std::uint8_t* r = vlp16::record_at(p.data(), block, record);
  return {vlp16::read_u16(r), r[2]};
}

Packet dual_packet() {
  Packet p{};
  vlp16::init_data_packet(p.data(), ReturnMode::dual, kVlp16Product, 4242);
  for (std::size_t g = 0; g < 6; ++g) {
    vlp16::set_group_azimuth(p.data(), ReturnMode::dual, g,
                             static_cast<std::uint16_t>(3000 + 40 * g));
  }
  return p;
}

// The pair that set_dual_from_echoes writes for these echoes (group 2, record 9).
struct Pair {
  Record last;       // even block
  Record strongest;  // odd block
};

Pair encode_beam(const std::vector<Echo>& echoes, std::size_t count) {
  Packet p = dual_packet();
  vlp16::set_dual_from_echoes(p.data(), 2, 9, echoes.data(), count);
  return {read_record(p, 4, 9), read_record(p, 5, 9)};
}

Pair encode_beam(const std::vector<Echo>& echoes) { return encode_beam(echoes, echoes.size()); }

void expect_record(const Record& r, int distance_raw, int intensity) {
  EXPECT_EQ(r.distance_raw, distance_raw);
  EXPECT_EQ(r.intensity, intensity);
}

std::vector<Point> decode(const Packet& p) {
  SensorPipeline pipeline;
  PipelineConfig config;
  config.sensor = SensorModel::vlp16;
  EXPECT_EQ(pipeline.configure(config), Status::ok);
  PointBuffer<vlp16::kMaxReturnsPerPacket> buffer;
  EXPECT_TRUE(pipeline.process_datagram(p.data(), p.size(), kNoHostTime, &buffer).decoded);
  return std::vector<Point>(buffer.begin(), buffer.end());
}

// ---- packet skeleton ----------------------------------------------------------------------

TEST(Encoder, InitDataPacketWritesFlagsTimestampAndFactoryBytesAndClearsTheRest) {
  Packet p{};
  std::fill(p.begin(), p.end(), std::uint8_t{0xAB});
  vlp16::init_data_packet(p.data(), ReturnMode::last, 0x24, 0x01020304U);
  for (std::size_t b = 0; b < 12; ++b) {
    EXPECT_EQ(p[100 * b], 0xFF);
    EXPECT_EQ(p[100 * b + 1], 0xEE);
    for (std::size_t i = 2; i < 100; ++i) {
      ASSERT_EQ(p[100 * b + i], 0) << "block " << b << " byte " << i;
    }
  }
  EXPECT_EQ(p[1200], 0x04);
  EXPECT_EQ(p[1201], 0x03);
  EXPECT_EQ(p[1202], 0x02);
  EXPECT_EQ(p[1203], 0x01);
  EXPECT_EQ(p[1204], 0x38);
  EXPECT_EQ(p[1205], 0x24);
}

TEST(Encoder, GroupAzimuthFillsOneBlockInSingleModeAndBothBlocksOfAPairInDualMode) {
  Packet s{};
  vlp16::init_data_packet(s.data(), ReturnMode::strongest, kVlp16Product, 0);
  vlp16::set_group_azimuth(s.data(), ReturnMode::strongest, 3, 0x1234);
  EXPECT_EQ(vlp16::block_azimuth(s.data(), 3), 0x1234);
  EXPECT_EQ(s[302], 0x34);  // little-endian
  EXPECT_EQ(s[303], 0x12);
  EXPECT_EQ(vlp16::block_azimuth(s.data(), 2), 0);
  EXPECT_EQ(vlp16::block_azimuth(s.data(), 4), 0);
  Packet d{};
  vlp16::init_data_packet(d.data(), ReturnMode::dual, kVlp16Product, 0);
  vlp16::set_group_azimuth(d.data(), ReturnMode::dual, 3, 35999);
  EXPECT_EQ(vlp16::block_azimuth(d.data(), 6), 35999);
  EXPECT_EQ(vlp16::block_azimuth(d.data(), 7), 35999);
  EXPECT_EQ(vlp16::block_azimuth(d.data(), 5), 0);
  EXPECT_EQ(vlp16::block_azimuth(d.data(), 8), 0);
}

TEST(Encoder, SingleReturnWritesOneRecordAndClearsTheIntensityOfAnEmptyOne) {
  Packet p{};
  vlp16::init_data_packet(p.data(), ReturnMode::strongest, kVlp16Product, 0);
  vlp16::set_single_return(p.data(), 7, 31, Echo{0xBEEF, 99});
  expect_record(read_record(p, 7, 31), 0xBEEF, 99);
  EXPECT_EQ(p[7 * 100 + 4 + 31 * 3], 0xEF);
  EXPECT_EQ(p[7 * 100 + 4 + 31 * 3 + 1], 0xBE);
  expect_record(read_record(p, 7, 30), 0, 0);
  vlp16::set_single_return(p.data(), 7, 31, Echo{0, 99});
  expect_record(read_record(p, 7, 31), 0, 0);  // no return carries no reflectivity
}

TEST(Encoder, DualPairPutsLastInTheEvenBlockAndStrongestInTheOdd) {
  Packet p = dual_packet();
  vlp16::set_dual_pair(p.data(), 5, 0, /*strongest=*/Echo{111, 1}, /*last=*/Echo{222, 2});
  expect_record(read_record(p, 10, 0), 222, 2);
  expect_record(read_record(p, 11, 0), 111, 1);
}

// ---- set_dual_from_echoes -----------------------------------------------------------------

TEST(DualFromEchoes, SingleEchoFillsBothBlocksIdentically) {
  const Pair pair = encode_beam({Echo{1500, 70}});
  expect_record(pair.last, 1500, 70);
  expect_record(pair.strongest, 1500, 70);
}

TEST(DualFromEchoes, StrongestNearerThanLastGoesToTheOddBlock) {
  const Pair pair = encode_beam({Echo{1000, 200}, Echo{3000, 50}});
  expect_record(pair.last, 3000, 50);
  expect_record(pair.strongest, 1000, 200);
}

// "Strongest" is by received power, intensity / distance^2 (vlp16_encoder.hpp): the
// intensity byte is reflectivity calibrated for range. In the comments below, power is
// given as intensity / (distance_raw / 1000)^2.
TEST(DualFromEchoes, StrongestIsByReceivedPowerNotByTheIntensityByte) {
  // 1000/30 -> 30, 2000/100 -> 25, 3000/20 -> 2.2: the dimmer near echo is the strongest.
  const Pair pair = encode_beam({Echo{2000, 100}, Echo{1000, 30}, Echo{3000, 20}});
  expect_record(pair.last, 3000, 20);
  expect_record(pair.strongest, 1000, 30);
  // Equal intensity bytes: the nearer echo received more power.
  const Pair equal = encode_beam({Echo{3000, 80}, Echo{1000, 80}, Echo{2000, 80}});
  expect_record(equal.last, 3000, 80);
  expect_record(equal.strongest, 1000, 80);
}

TEST(DualFromEchoes, StrongestThatIsAlsoLastGivesTheOddBlockTheSecondStrongest) {
  // The farthest echo is the strongest (a bright wall behind light fog): 4000/255 -> 15.9,
  // 2000/60 -> 15, 1000/10 -> 10. The odd block gets the second strongest, 2000, although
  // 1000 is nearer.
  const Pair pair = encode_beam({Echo{1000, 10}, Echo{4000, 255}, Echo{2000, 60}});
  expect_record(pair.last, 4000, 255);
  expect_record(pair.strongest, 2000, 60);
}

TEST(DualFromEchoes, InputOrderDoesNotMatter) {
  // Powers: 4000/255 -> 15.9 (strongest and last), 2000/60 -> 15, 3000/100 -> 11.1, 1000/10 -> 10.
  std::vector<Echo> echoes = {Echo{1000, 10}, Echo{4000, 255}, Echo{2000, 60}, Echo{3000, 100}};
  const auto by_distance = [](const Echo& a, const Echo& b) {
    return a.distance_raw < b.distance_raw;
  };
  std::sort(echoes.begin(), echoes.end(), by_distance);
  int permutations = 0;
  do {
    const Pair pair = encode_beam(echoes);
    expect_record(pair.last, 4000, 255);
    expect_record(pair.strongest, 2000, 60);
    ++permutations;
  } while (std::next_permutation(echoes.begin(), echoes.end(), by_distance));
  EXPECT_EQ(permutations, 24);
}

TEST(DualFromEchoes, PowerTieGoesToTheNearerEcho) {
  {
    // 2000/80 -> 20 and 1000/20 -> 20 tie; 3000/10 -> 1.1.
    const Pair pair = encode_beam({Echo{2000, 80}, Echo{1000, 20}, Echo{3000, 10}});
    expect_record(pair.last, 3000, 10);
    expect_record(pair.strongest, 1000, 20);
  }
  {
    // Tie between the last (2000/40 -> 10) and a nearer echo (1000/10 -> 10): the nearer
    // one is the strongest, so the pair is distinct (not "strongest is last").
    const Pair pair = encode_beam({Echo{2000, 40}, Echo{1000, 10}});
    expect_record(pair.last, 2000, 40);
    expect_record(pair.strongest, 1000, 10);
  }
  {
    // Tie for second strongest after the strongest (4000/255 -> 15.9) turned out to be the
    // last: 2000/40 -> 10 and 1000/10 -> 10.
    const Pair pair = encode_beam({Echo{4000, 255}, Echo{2000, 40}, Echo{1000, 10}});
    expect_record(pair.last, 4000, 255);
    expect_record(pair.strongest, 1000, 10);
  }
}

TEST(DualFromEchoes, ZeroDistancesAreIgnored) {
  const Pair pair = encode_beam({Echo{0, 255}, Echo{1500, 10}, Echo{0, 200}});
  expect_record(pair.last, 1500, 10);
  expect_record(pair.strongest, 1500, 10);
}

TEST(DualFromEchoes, NoEchoOrOnlyZeroDistancesLeavesBothBlocksEmpty) {
  Packet p = dual_packet();
  vlp16::set_dual_pair(p.data(), 2, 9, Echo{700, 7}, Echo{800, 8});  // overwritten below
  const std::vector<Echo> zeros = {Echo{0, 90}, Echo{0, 91}};
  vlp16::set_dual_from_echoes(p.data(), 2, 9, zeros.data(), zeros.size());
  expect_record(read_record(p, 4, 9), 0, 0);
  expect_record(read_record(p, 5, 9), 0, 0);
  vlp16::set_dual_pair(p.data(), 2, 9, Echo{700, 7}, Echo{800, 8});
  vlp16::set_dual_from_echoes(p.data(), 2, 9, nullptr, 0);
  expect_record(read_record(p, 4, 9), 0, 0);
  expect_record(read_record(p, 5, 9), 0, 0);
}

TEST(DualFromEchoes, EchoesAtTheLastDistanceAreOneEcho) {
  // Two echoes at the same range cannot be told apart by the decoder; the second strongest
  // is chosen among the others only.
  {
    const Pair pair = encode_beam({Echo{3000, 200}, Echo{3000, 10}});
    expect_record(pair.last, 3000, 200);
    expect_record(pair.strongest, 3000, 200);
  }
  {
    const Pair pair = encode_beam({Echo{3000, 200}, Echo{3000, 150}, Echo{1000, 5}});
    expect_record(pair.last, 3000, 200);
    expect_record(pair.strongest, 1000, 5);
  }
  {
    // The last is the first listed of the farthest; a later entry at the same range can
    // still be the strongest (3000/200 -> 22.2 beats 1000/15 -> 15): the pair then decodes
    // as one echo with the stronger byte.
    Packet p = dual_packet();
    const std::vector<Echo> echoes = {Echo{3000, 10}, Echo{3000, 200}, Echo{1000, 15}};
    vlp16::set_dual_from_echoes(p.data(), 2, 9, echoes.data(), echoes.size());
    expect_record(read_record(p, 4, 9), 3000, 10);
    expect_record(read_record(p, 5, 9), 3000, 200);
    const std::vector<Point> points = decode(p);
    ASSERT_EQ(points.size(), 1U);
    EXPECT_EQ(points[0].echo, kEchoBoth);
    EXPECT_EQ(points[0].intensity, 200);
  }
}

TEST(DualFromEchoes, ReadsAtMostEightEchoes) {
  // Echo i (1..8) at 100 * i with intensity i: power falls as 1 / i, so echo 1 is the
  // strongest and echo 8 the last.
  std::vector<Echo> echoes;
  for (int i = 1; i <= 8; ++i) {
    echoes.push_back(Echo{static_cast<std::uint16_t>(100 * i), static_cast<std::uint8_t>(i)});
  }
  echoes.push_back(Echo{5000, 255});  // ninth: the farthest, so it would be the last if read
  const Pair pair = encode_beam(echoes);
  expect_record(pair.last, 800, 8);
  expect_record(pair.strongest, 100, 1);
  // With count 3 only three are read.
  const Pair three = encode_beam(echoes, 3);
  expect_record(three.last, 300, 3);
  expect_record(three.strongest, 100, 1);
}

TEST(DualFromEchoes, TouchesOnlyItsOwnRecordPair) {
  Packet p = dual_packet();
  const Packet before = p;
  const std::vector<Echo> echoes = {Echo{1000, 20}, Echo{2000, 10}};
  vlp16::set_dual_from_echoes(p.data(), 2, 9, echoes.data(), echoes.size());
  std::size_t changed = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] != before[i]) {
      const std::size_t block = i / 100;
      const std::size_t record = (i % 100 - 4) / 3;
      EXPECT_TRUE((block == 4 || block == 5) && record == 9) << "byte " << i;
      ++changed;
    }
  }
  EXPECT_EQ(changed, 6U);
}

// ---- round trips --------------------------------------------------------------------------

struct IntendedPoint {
  std::size_t record;
  std::uint16_t distance_raw;
  std::uint8_t intensity;
  std::uint8_t echo;
};

TEST(EncoderRoundTrip, DualBeamsDecodeToTheIntendedEchoes) {
  Packet p = dual_packet();
  // Group 1; per record the echoes of one beam and the points the decoder must give.
  struct Beam {
    std::vector<Echo> echoes;
    std::vector<IntendedPoint> expected;
  };
  const std::vector<Beam> beams = {
      {{}, {}},
      {{Echo{1200, 40}}, {{1, 1200, 40, kEchoBoth}}},
      {{Echo{400, 90}, Echo{5000, 30}}, {{2, 400, 90, kEcho1}, {2, 5000, 30, kEcho2}}},
      // The last is also the strongest (4000/255 -> 15.9 > 1000/10 -> 10 > 2000/30 -> 7.5):
      // the odd block carries the second strongest.
      {{Echo{1000, 10}, Echo{2000, 30}, Echo{4000, 255}},
       {{3, 1000, 10, kEcho1}, {3, 4000, 255, kEcho2}}},
      {{Echo{0, 50}, Echo{65535, 1}}, {{4, 65535, 1, kEchoBoth}}},
      {{Echo{1, 0}}, {{5, 1, 0, kEchoBoth}}},
  };
  for (std::size_t r = 0; r < beams.size(); ++r) {
    vlp16::set_dual_from_echoes(p.data(), 1, r, beams[r].echoes.data(), beams[r].echoes.size());
  }
  std::vector<IntendedPoint> expected;
  for (const Beam& b : beams) {
    expected.insert(expected.end(), b.expected.begin(), b.expected.end());
  }
  const std::vector<Point> points = decode(p);
  ASSERT_EQ(points.size(), expected.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(points[i].laser, expected[i].record);
    EXPECT_EQ(points[i].distance_mm, 2U * expected[i].distance_raw);
    EXPECT_EQ(points[i].intensity, expected[i].intensity);
    EXPECT_EQ(points[i].echo, expected[i].echo);
    // Group 1 at 30.40 deg, step 40: record r fires r/48 of the step later.
    EXPECT_EQ(points[i].azimuth_cdeg,
              3040 + std::lround(40.0 * static_cast<double>(expected[i].record) / 48.0));
  }
  // Geometry against the reference: within 1 mm (mm rounding plus Q1.30 tables).
  const auto ref = test::reference_decode(p.data(), p.size(), test::kReferenceVlp16Elevation);
  ASSERT_EQ(ref.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR(points[i].x_mm, ref[i].x * 1000.0, 1.0);
    EXPECT_NEAR(points[i].y_mm, ref[i].y * 1000.0, 1.0);
    EXPECT_NEAR(points[i].z_mm, ref[i].z * 1000.0, 1.0);
    EXPECT_EQ(points[i].echo, ref[i].echo);
  }
}

TEST(EncoderRoundTrip, StreamOfSingleReturnsDecodesToTheWrittenRanges) {
  test::StreamSpec spec;
  spec.mode = ReturnMode::last;
  spec.start_azimuth_cdeg = 35900.0;  // wraps inside the first packet
  const auto fill = [](Packet& packet, std::size_t group, std::uint16_t) {
    for (std::size_t k = 0; k < 32; ++k) {
      const auto d = static_cast<std::uint16_t>(k == 7 ? 0 : 1000 + 100 * group + k);
      vlp16::set_single_return(packet.data(), group, k, Echo{d, static_cast<std::uint8_t>(k)});
    }
  };
  const std::vector<Packet> packets = test::make_stream(spec, 3, fill);
  SensorPipeline pipeline;
  PipelineConfig config;
  config.sensor = SensorModel::vlp16;
  ASSERT_EQ(pipeline.configure(config), Status::ok);
  for (const Packet& packet : packets) {
    PointBuffer<vlp16::kMaxReturnsPerPacket> buffer;
    ASSERT_TRUE(
        pipeline.process_datagram(packet.data(), packet.size(), kNoHostTime, &buffer).decoded);
    ASSERT_EQ(buffer.size(), 12U * 31U);
    std::size_t i = 0;
    for (std::size_t b = 0; b < 12; ++b) {
      for (std::size_t k = 0; k < 32; ++k) {
        if (k == 7) {
          continue;
        }
        EXPECT_EQ(buffer[i].distance_mm, 2U * (1000U + 100U * b + k));
        EXPECT_EQ(buffer[i].intensity, k);
        EXPECT_EQ(buffer[i].echo, kEcho1);
        EXPECT_LT(buffer[i].azimuth_cdeg, 36000);
        ++i;
      }
    }
  }
  EXPECT_EQ(pipeline.counters().data_packets, 3U);
  EXPECT_EQ(pipeline.counters().missing_packets, 0U);
}

}  // namespace
}  // namespace lidarwx
