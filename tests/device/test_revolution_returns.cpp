// Whole-revolution accumulator (revolution_returns.hpp) and the version-4 features built
// from it: hand-built groups with known counts and percentiles, an empty revolution, a
// revolution without upper channels, and the same features from the same stream twice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "lidarwx/features.hpp"
#include "lidarwx/revolution_returns.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/vlp16_encoder.hpp"
#include "support/packet_builder.hpp"

namespace lidarwx {
namespace {

using test::Packet;
using vlp16::Echo;
using vlp16::ReturnMode;

// A strongest-mode packet whose records all hold `echo_of(record)`, in block 0 only.
Packet single_block(Echo (*echo_of)(std::size_t record)) {
  Packet p{};
  vlp16::init_data_packet(p.data(), ReturnMode::strongest, 0x22, 1000);
  for (std::size_t r = 0; r < vlp16::kRecordsPerBlock; ++r) {
    vlp16::set_single_return(p.data(), 0, r, echo_of(r));
  }
  return p;
}

RevolutionReturns vlp16_accumulator() {
  RevolutionReturns acc;
  acc.configure(*laser_geometry(SensorModel::vlp16));
  return acc;
}

std::size_t band_of_vlp16_laser(std::size_t laser) {
  const std::int16_t e = laser_geometry(SensorModel::vlp16)->elevation_cdeg[laser];
  return e < -800 ? 0U : e < 0 ? 1U : e < 800 ? 2U : 3U;
}

TEST(RevolutionReturns, VlpSixteenHasFourLasersPerBand) {
  const RevolutionReturns acc = [] {
    RevolutionReturns a = vlp16_accumulator();
    const Packet p = single_block([](std::size_t) { return Echo{}; });
    a.add_group(vlp16::record_at(p.data(), 0, 0), false);
    return a;
  }();
  const RevolutionSummary s = acc.summary();
  for (std::size_t b = 0; b < kElevationBands; ++b) {
    EXPECT_EQ(s.firings[b], 8U) << b;  // 4 lasers x 2 firing sequences
    EXPECT_EQ(s.empty[b], 8U) << b;
  }
  EXPECT_EQ(s.returns, 0U);
  EXPECT_EQ(s.reference_returns, 0U);
}

TEST(RevolutionReturns, CountsEmptyFiringsPerBandAndBuildsTheRangeHistogram) {
  RevolutionReturns acc = vlp16_accumulator();
  // Laser k returns at k + 0.25 m (raw 500 k + 125) except the lasers of band 3: none.
  const Packet p = single_block([](std::size_t r) {
    const std::size_t laser = r & 15U;
    if (band_of_vlp16_laser(laser) == 3U) {
      return Echo{};
    }
    return Echo{static_cast<std::uint16_t>(500U * laser + 125U), 10};
  });
  acc.add_group(vlp16::record_at(p.data(), 0, 0), false);
  const RevolutionSummary s = acc.summary();
  EXPECT_EQ(s.empty[0], 0U);
  EXPECT_EQ(s.empty[1], 0U);
  EXPECT_EQ(s.empty[2], 0U);
  EXPECT_EQ(s.empty[3], 8U);
  EXPECT_EQ(s.returns, 24U);
  // The 12 lasers with a return, twice each; their ranges in metres are the laser indices.
  std::vector<std::size_t> ranges;
  for (std::size_t laser = 0; laser < 16; ++laser) {
    if (band_of_vlp16_laser(laser) != 3U) {
      ranges.push_back(laser);
      ranges.push_back(laser);
    }
  }
  std::sort(ranges.begin(), ranges.end());
  EXPECT_EQ(s.range_p50_bin, ranges[11]);  // nearest rank ceil(0.5 * 24) = 12
  EXPECT_EQ(s.range_p90_bin, ranges[21]);  // ceil(0.9 * 24) = 22
  EXPECT_EQ(s.far[0], 0U);
  // 5..40 m reference: lasers 5.. (raw >= 2500).
  std::uint32_t reference = 0;
  for (const std::size_t m : ranges) {
    reference += m >= 5U ? 1U : 0U;
  }
  EXPECT_EQ(s.reference_returns, reference);
  EXPECT_EQ(s.reference_median_byte, 10U);  // all at intensity 10
  EXPECT_EQ(s.reference_below, 0U);
  EXPECT_EQ(s.reference_at, reference);
}

TEST(RevolutionReturns, FarSharesAndReferenceEdgesAreInclusive) {
  RevolutionReturns acc = vlp16_accumulator();
  // Records 0..7 at 19.998 m, 8..15 at exactly 20 m, 16..23 at 40 m, 24..31 at 4.998 m.
  const Packet p = single_block([](std::size_t r) {
    const std::uint16_t raw[4] = {9999, 10000, 20000, 2499};
    return Echo{raw[r / 8U], static_cast<std::uint8_t>(r / 8U)};
  });
  acc.add_group(vlp16::record_at(p.data(), 0, 0), false);
  const RevolutionSummary s = acc.summary();
  EXPECT_EQ(s.returns, 32U);
  EXPECT_EQ(s.far[0], 16U);
  EXPECT_EQ(s.far[1], 8U);
  // Reference 5..40 m inclusive: the 19.998, 20 and 40 m records, intensities 0, 1, 2.
  EXPECT_EQ(s.reference_returns, 24U);
  // Median of 8 x 0, 8 x 1, 8 x 2: half = 12 of 24 falls in byte 1's bin, 8 below it.
  EXPECT_EQ(s.reference_median_byte, 1U);
  EXPECT_EQ(s.reference_below, 8U);
  EXPECT_EQ(s.reference_at, 8U);
}

TEST(RevolutionReturns, DualUsesTheStrongestReturnAndTheLastWhenThereIsNoStrongest) {
  RevolutionReturns acc = vlp16_accumulator();
  Packet p{};
  vlp16::init_data_packet(p.data(), ReturnMode::dual, 0x22, 1000);
  for (std::size_t r = 0; r < vlp16::kRecordsPerBlock; ++r) {
    if (r < 8) {
      vlp16::set_dual_pair(p.data(), 0, r, Echo{1500, 50}, Echo{30000, 5});  // 3 m strongest
    } else if (r < 16) {
      vlp16::set_dual_pair(p.data(), 0, r, Echo{}, Echo{30000, 5});  // last only: 60 m
    }  // 16..31: nothing
  }
  acc.add_group(vlp16::record_at(p.data(), 0, 0), true);
  const RevolutionSummary s = acc.summary();
  EXPECT_EQ(s.returns, 16U);
  EXPECT_EQ(s.far[1], 8U);
  EXPECT_EQ(s.range_p50_bin, 3U);
  EXPECT_EQ(s.range_p90_bin, 60U);
  std::uint32_t empty = 0;
  for (const std::uint32_t e : s.empty) {
    empty += e;
  }
  EXPECT_EQ(empty, 16U);
  EXPECT_EQ(s.reference_returns, 0U);  // 3 m is too near, 60 m too far
}

TEST(RevolutionReturns, ResetClearsCountsAndKeepsTheBands) {
  RevolutionReturns acc = vlp16_accumulator();
  const Packet p = single_block([](std::size_t) { return Echo{5000, 7}; });
  acc.add_group(vlp16::record_at(p.data(), 0, 0), false);
  acc.reset();
  EXPECT_EQ(acc.summary().returns, 0U);
  EXPECT_EQ(acc.summary().firings[0], 0U);
  acc.add_group(vlp16::record_at(p.data(), 0, 0), false);
  EXPECT_EQ(acc.summary().firings[3], 8U);
}

// --- Features of whole revolutions through the pipeline. ---

std::vector<FrameResult> run(const std::vector<Packet>& packets) {
  SensorPipeline pipeline;
  PipelineConfig config;
  config.sensor = SensorModel::vlp16;
  EXPECT_EQ(pipeline.configure(config), Status::ok);
  std::vector<FrameResult> frames;
  for (const Packet& p : packets) {
    const DatagramOutcome out = pipeline.process_datagram(p.data(), p.size(), 0);
    for (std::uint8_t i = 0; i < out.frames_completed; ++i) {
      frames.push_back(pipeline.completed_frame(i));
    }
  }
  return frames;
}

std::vector<FrameResult> complete_frames(const std::vector<FrameResult>& frames) {
  std::vector<FrameResult> out;
  for (const FrameResult& f : frames) {
    if (f.info.complete) {
      out.push_back(f);
    }
  }
  return out;
}

constexpr std::size_t kThreeRevolutions = 3 * 76;

TEST(RevolutionFeatures, AFullyEmptyRevolutionIsAllEmptyWithNoRangeOrIntensity) {
  test::StreamSpec spec;
  const auto frames = complete_frames(
      run(test::make_stream(spec, kThreeRevolutions,
                            test::uniform_filler(ReturnMode::strongest, Echo{}, Echo{}))));
  ASSERT_GE(frames.size(), 1U);
  const FeatureVector& v = frames[0].features;
  for (const Feature f : {Feature::empty_band0, Feature::empty_band1, Feature::empty_band2,
                          Feature::empty_band3}) {
    ASSERT_TRUE(v.valid(f));
    EXPECT_EQ(v[f], 1.0);
  }
  for (const Feature f : {Feature::range_p50, Feature::range_p90, Feature::far_share_20m,
                          Feature::far_share_40m, Feature::rel_intensity}) {
    EXPECT_FALSE(v.valid(f));
    EXPECT_EQ(v[f], 0.0);
  }
  for (const Feature f : {Feature::iso1_r0, Feature::iso2_r2}) {
    EXPECT_TRUE(v.valid(f));
    EXPECT_EQ(v[f], 0.0);
  }
}

// A road as a 32-beam sensor resampled to VLP-16 sees it: lasers above +8 deg without any
// return, the others on surfaces 4..30 m away. The upper band must read as empty (like a
// clear sky), the others as full, and the range features must come from the others.
TEST(RevolutionFeatures, ARevolutionWithoutUpperChannelsEmptiesOnlyTheUpperBand) {
  test::StreamSpec spec;
  test::PacketStream stream(spec);
  std::vector<Packet> packets;
  for (std::size_t i = 0; i < kThreeRevolutions; ++i) {
    packets.push_back(stream.next([](Packet& p, std::size_t group, std::uint16_t) {
      for (std::size_t r = 0; r < vlp16::kRecordsPerBlock; ++r) {
        const std::size_t laser = r & 15U;
        if (band_of_vlp16_laser(laser) == 3U) {
          continue;
        }
        // Range grows with the laser index: 4 m + 2 m per laser, intensity 20.
        vlp16::set_single_return(p.data(), group, r,
                                 Echo{static_cast<std::uint16_t>(2000U + 1000U * laser), 20});
      }
    }));
  }
  const auto frames = complete_frames(run(packets));
  ASSERT_GE(frames.size(), 1U);
  const FeatureVector& v = frames[0].features;
  EXPECT_EQ(v[Feature::empty_band0], 0.0);
  EXPECT_EQ(v[Feature::empty_band1], 0.0);
  EXPECT_EQ(v[Feature::empty_band2], 0.0);
  EXPECT_EQ(v[Feature::empty_band3], 1.0);
  // 12 lasers at 4 + 2 k m (k = laser index without band 3), each equally often.
  std::vector<double> ranges;
  for (std::size_t laser = 0; laser < 16; ++laser) {
    if (band_of_vlp16_laser(laser) != 3U) {
      ranges.push_back(std::floor(4.0 + 2.0 * static_cast<double>(laser)) + 0.5);
    }
  }
  std::sort(ranges.begin(), ranges.end());
  EXPECT_EQ(v[Feature::range_p50], ranges[5]);   // nearest rank 6 of 12 lasers
  EXPECT_EQ(v[Feature::range_p90], ranges[10]);  // ceil(10.8) = 11
  std::size_t far20 = 0;
  for (const double r : ranges) {
    far20 += r >= 20.0 ? 1U : 0U;
  }
  EXPECT_DOUBLE_EQ(v[Feature::far_share_20m], static_cast<double>(far20) / 12.0);
  // Every return in the ROI and the reference at intensity 20: relative intensity 1.
  ASSERT_TRUE(v.valid(Feature::rel_intensity));
  EXPECT_EQ(v[Feature::rel_intensity], 1.0);
}

TEST(RevolutionFeatures, RelativeIntensityDoesNotChangeWhenTheGainDoes) {
  for (const unsigned gain : {1U, 4U, 12U}) {
    test::StreamSpec spec;
    const auto frames = complete_frames(run(test::make_stream(
        spec, kThreeRevolutions,
        test::uniform_filler(ReturnMode::strongest,
                             Echo{5000, static_cast<std::uint8_t>(10U * gain)}, Echo{}))));
    ASSERT_GE(frames.size(), 1U);
    EXPECT_EQ(frames[0].features[Feature::rel_intensity], 1.0) << gain;
  }
}

TEST(RevolutionFeatures, TheSameStreamGivesTheSameBitsTwice) {
  test::StreamSpec spec;
  spec.mode = ReturnMode::dual;
  test::PacketStream stream(spec);
  std::vector<Packet> packets;
  std::uint32_t lcg = 12345;
  for (std::size_t i = 0; i < kThreeRevolutions; ++i) {
    packets.push_back(stream.next([&lcg](Packet& p, std::size_t group, std::uint16_t) {
      for (std::size_t r = 0; r < vlp16::kRecordsPerBlock; ++r) {
        lcg = lcg * 1664525U + 1013904223U;
        const auto d = static_cast<std::uint16_t>((lcg >> 8) % 40000U);
        const auto in = static_cast<std::uint8_t>(lcg >> 24);
        // A quarter of the firings without any return, the others with two.
        const bool none = (lcg & 3U) == 0U;
        const auto last = static_cast<std::uint16_t>(none ? 0U : d + (lcg & 0x3FFU));
        vlp16::set_dual_pair(p.data(), group, r, Echo{none ? std::uint16_t{0} : d, in},
                             Echo{last, std::uint8_t{3}});
      }
    }));
  }
  const auto a = run(packets);
  const auto b = run(packets);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 2U);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].features.valid_mask, b[i].features.valid_mask);
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      EXPECT_EQ(std::memcmp(&a[i].features.value[f], &b[i].features.value[f], sizeof(double)), 0)
          << feature_name(static_cast<Feature>(f));
    }
  }
  EXPECT_TRUE(a[1].features.valid(Feature::rel_intensity));
  EXPECT_GT(a[1].features[Feature::empty_band0], 0.0);
  EXPECT_LT(a[1].features[Feature::empty_band0], 1.0);
}

}  // namespace
}  // namespace lidarwx
