// The library's decoder against the independent double-precision reference decoder
// (tests/device/support/reference_decoder.cpp), on every VLP-16 recording in tests/data and on a
// synthetic dual-return stream. Per data packet: the same number of points in the same
// order, identical laser, echo and intensity, and x, y, z within 1 mm for at least 99.9 %
// of the points (the maximal deviation is printed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/point_buffer.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/time_resolution.hpp"
#include "lidarwx/vlp16_encoder.hpp"
#include "support/packet_builder.hpp"
#include "support/pipeline_runner.hpp"
#include "support/reference_decoder.hpp"

namespace lidarwx {
namespace {

using vlp16::Echo;
using vlp16::ReturnMode;

// Library points are whole millimetres (rounding error <= 0.5 mm), computed with Q1.30
// sine tables and a 2^-15 truncation of the horizontal range (< 0.001 mm at 131 m).
// 1 mm covers both; the reference itself is exact to double precision.
constexpr double kToleranceMm = 1.0;
constexpr double kRequiredFraction = 0.999;

struct Agreement {
  std::size_t packets = 0;
  std::size_t points = 0;
  std::size_t within = 0;  // all three coordinates within kToleranceMm
  double max_dx = 0.0, max_dy = 0.0, max_dz = 0.0;
  std::size_t attribute_mismatches = 0;  // laser, echo, intensity, range or azimuth
  std::size_t count_mismatches = 0;
  std::size_t echo_counts[4] = {0, 0, 0, 0};

  double max_deviation() const { return std::max(max_dx, std::max(max_dy, max_dz)); }
};

// Decodes one datagram with the library (through the pipeline) and the reference.
void compare_packet(SensorPipeline& pipeline, const std::uint8_t* data, std::size_t size,
                    std::int64_t host_time_us, Agreement& a) {
  PointBuffer<vlp16::kMaxReturnsPerPacket> buffer;
  const DatagramOutcome outcome = pipeline.process_datagram(data, size, host_time_us, &buffer);
  ASSERT_TRUE(outcome.decoded) << "packet " << a.packets << ": " << vlp16::to_string(outcome.check);
  const std::vector<test::ReferencePoint> ref =
      test::reference_decode(data, size, test::kReferenceVlp16Elevation);
  ++a.packets;
  if (ref.size() != buffer.size()) {
    ++a.count_mismatches;
    ADD_FAILURE() << "packet " << a.packets - 1 << ": library " << buffer.size()
                  << " points, reference " << ref.size();
    return;
  }
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const Point& p = buffer[i];
    const test::ReferencePoint& r = ref[i];
    const bool same = p.laser == r.laser && p.echo == r.echo && p.intensity == r.intensity &&
                      static_cast<double>(p.distance_mm) == std::round(r.distance * 1000.0) &&
                      static_cast<double>(p.azimuth_cdeg) == std::round(r.azimuth_deg * 100.0);
    if (!same) {
      if (a.attribute_mismatches < 5) {
        ADD_FAILURE() << "packet " << a.packets - 1 << " point " << i << ": library laser "
                      << int{p.laser} << " echo " << int{p.echo} << " intensity "
                      << int{p.intensity} << " range " << p.distance_mm << " azimuth "
                      << p.azimuth_cdeg << "; reference " << r.laser << " " << r.echo << " "
                      << r.intensity << " " << r.distance << " " << r.azimuth_deg;
      }
      ++a.attribute_mismatches;
    }
    const double dx = std::fabs(static_cast<double>(p.x_mm) - r.x * 1000.0);
    const double dy = std::fabs(static_cast<double>(p.y_mm) - r.y * 1000.0);
    const double dz = std::fabs(static_cast<double>(p.z_mm) - r.z * 1000.0);
    a.max_dx = std::max(a.max_dx, dx);
    a.max_dy = std::max(a.max_dy, dy);
    a.max_dz = std::max(a.max_dz, dz);
    a.within += (dx <= kToleranceMm && dy <= kToleranceMm && dz <= kToleranceMm) ? 1U : 0U;
    ++a.points;
    if (r.echo >= 1 && r.echo <= 3) {
      ++a.echo_counts[r.echo];
    }
  }
}

void expect_agreement(const Agreement& a, const std::string& what) {
  std::cout << "[agreement] " << what << ": " << a.packets << " packets, " << a.points
            << " points (echo1 " << a.echo_counts[1] << ", echo2 " << a.echo_counts[2] << ", both "
            << a.echo_counts[3] << "), within " << kToleranceMm << " mm: " << a.within
            << ", max |dx| " << a.max_dx << " mm, |dy| " << a.max_dy << " mm, |dz| " << a.max_dz
            << " mm\n";
  testing::Test::RecordProperty("points", static_cast<int>(a.points));
  testing::Test::RecordProperty("max_deviation_um", static_cast<int>(a.max_deviation() * 1000.0));
  EXPECT_EQ(a.count_mismatches, 0U);
  EXPECT_EQ(a.attribute_mismatches, 0U);
  ASSERT_GT(a.points, 0U);
  EXPECT_GE(static_cast<double>(a.within), kRequiredFraction * static_cast<double>(a.points))
      << a.within << " of " << a.points << " within " << kToleranceMm << " mm";
}

void configure_vlp16(SensorPipeline& pipeline) {
  PipelineConfig config;
  // Early VLP-16 firmware stamps the HDL-32E product byte: name the model, so that
  // every packet is decoded (detection is tested elsewhere).
  config.sensor = SensorModel::vlp16;
  ASSERT_EQ(pipeline.configure(config), Status::ok);
}

// ---- recordings ---------------------------------------------------------------------------

struct Recording {
  const char* name;
  std::size_t data_packets;
};

class RecordingAgreement : public testing::TestWithParam<Recording> {};

TEST_P(RecordingAgreement, LibraryMatchesTheReferenceOnEveryPacket) {
  const Recording rec = GetParam();
  std::vector<host::RecordedDatagram> datagrams;
  std::string error;
  ASSERT_TRUE(host::read_recording(std::string(LIDARWX_TEST_DATA_DIR) + "/" + rec.name,
                                   host::CaptureOptions{}, &datagrams, &error))
      << error;
  SensorPipeline pipeline;
  configure_vlp16(pipeline);
  Agreement a;
  for (const host::RecordedDatagram& d : datagrams) {
    if (d.bytes.size() != vlp16::kDataPacketSize) {
      continue;  // position packets
    }
    compare_packet(pipeline, d.bytes.data(), d.bytes.size(), d.host_time_us, a);
    if (HasFatalFailure()) {
      return;
    }
  }
  EXPECT_EQ(a.packets, rec.data_packets);
  // Real scenes: most of the 384 records of a packet hold a return.
  EXPECT_GT(a.points, rec.data_packets * 100U);
  expect_agreement(a, rec.name);
}

// Every VLP-16 recording in tests/data (the HDL-32E one is not decoded by design).
INSTANTIATE_TEST_SUITE_P(TestData, RecordingAgreement,
                         testing::Values(Recording{"rustlidar_strongest_2018.pcap", 84},
                                         Recording{"rustlidar_strongest_2014_factory0x21.pcap", 84},
                                         Recording{"veloview_strongest_20hz_first400.pcap", 337},
                                         Recording{"einride_strongest_400pkts.bin", 400}),
                         [](const testing::TestParamInfo<Recording>& param_info) {
                           std::string name = param_info.param.name;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) {
                               ch = '_';
                             }
                           }
                           return name;
                         });

// ---- synthetic dual-return stream ---------------------------------------------------------

// Deterministic pseudo-random numbers (xorshift), so the stream is the same everywhere.
struct Xorshift {
  std::uint32_t state;
  std::uint32_t next() {
    state ^= state << 13U;
    state ^= state >> 17U;
    state ^= state << 5U;
    return state;
  }
  std::uint8_t intensity() { return static_cast<std::uint8_t>(next() & 0xFFU); }
};

// Fills dual-return groups with every kind of pair: none, only last, only strongest,
// equal ranges with different reflectivity bytes (one return, the odd block's byte), and
// one to four echoes of a beam encoded by the library's rule. Ranges 1..max_raw.
test::GroupFiller varied_dual_filler(Xorshift& rng, std::uint16_t max_raw) {
  return [&rng, max_raw](test::Packet& packet, std::size_t group, std::uint16_t) {
    const auto distance = [&rng, max_raw] {
      return static_cast<std::uint16_t>(1U + rng.next() % max_raw);
    };
    for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
      const std::uint32_t kind = rng.next() % 8U;
      if (kind == 0U) {
        vlp16::set_dual_pair(packet.data(), group, k, Echo{}, Echo{});
      } else if (kind == 1U) {
        vlp16::set_dual_pair(packet.data(), group, k, Echo{}, Echo{distance(), rng.intensity()});
      } else if (kind == 2U) {
        vlp16::set_dual_pair(packet.data(), group, k, Echo{distance(), rng.intensity()}, Echo{});
      } else if (kind == 3U) {
        const std::uint16_t d = distance();
        vlp16::set_dual_pair(packet.data(), group, k, Echo{d, rng.intensity()},
                             Echo{d, rng.intensity()});
      } else {
        Echo echoes[4];
        const std::size_t n = 1U + rng.next() % 4U;
        for (std::size_t e = 0; e < n; ++e) {
          echoes[e] = Echo{rng.next() % 10U == 0U ? std::uint16_t{0} : distance(), rng.intensity()};
        }
        vlp16::set_dual_from_echoes(packet.data(), group, k, echoes, n);
      }
    }
  };
}

class DualStreamAgreement : public testing::TestWithParam<double> {};

TEST_P(DualStreamAgreement, LibraryMatchesTheReferenceOnVariedEchoes) {
  test::StreamSpec spec;
  spec.mode = ReturnMode::dual;
  spec.rpm = GetParam();
  spec.start_azimuth_cdeg = 35000.0;  // crosses the 0 / 36000 wrap early
  test::PacketStream stream(spec);
  Xorshift rng{0x9E3779B9U ^ static_cast<std::uint32_t>(spec.rpm)};
  const test::GroupFiller fill = varied_dual_filler(rng, 65535);
  SensorPipeline pipeline;
  configure_vlp16(pipeline);
  Agreement a;
  const std::size_t packets = 400;  // more than one revolution at every tested rate
  for (std::size_t i = 0; i < packets; ++i) {
    const test::Packet p = stream.next(fill);
    compare_packet(pipeline, p.data(), p.size(), kNoHostTime, a);
    if (HasFatalFailure()) {
      return;
    }
  }
  EXPECT_EQ(a.packets, packets);
  // The stream really mixes the three kinds of dual returns.
  EXPECT_GT(a.echo_counts[1], a.points / 10U);
  EXPECT_GT(a.echo_counts[2], a.points / 10U);
  EXPECT_GT(a.echo_counts[3], a.points / 10U);
  EXPECT_EQ(pipeline.counters().data_packets, packets);
  EXPECT_GE(pipeline.counters().frames, 1U);  // a full turn: the 180 deg cut was crossed
  expect_agreement(a, "dual stream at " + std::to_string(static_cast<int>(spec.rpm)) + " rpm");
}

INSTANTIATE_TEST_SUITE_P(Rpm, DualStreamAgreement, testing::Values(300.0, 600.0, 1200.0),
                         [](const testing::TestParamInfo<double>& param_info) {
                           return "rpm" + std::to_string(static_cast<int>(param_info.param));
                         });

// ---- the pipeline's two paths -------------------------------------------------------------

// With a point buffer the pipeline decodes every return through walk_returns(); without one
// it takes a prefiltered hot path with its own copy of the dual-return rule. Both must put
// exactly the same returns into the ROI, so their frames must be identical.

struct Datagram {
  std::vector<std::uint8_t> bytes;
  std::int64_t host_time_us;
};

// Returns the number of ROI samples seen over all frames.
std::uint64_t expect_same_frames_with_and_without_points(const std::vector<Datagram>& datagrams,
                                                         DualCounting counting) {
  PipelineConfig config;
  config.sensor = SensorModel::vlp16;
  config.dual_counting = counting;
  SensorPipeline with_points;
  SensorPipeline hot;
  EXPECT_EQ(with_points.configure(config), Status::ok);
  EXPECT_EQ(hot.configure(config), Status::ok);
  std::uint64_t samples = 0;
  const auto compare = [&](std::uint8_t completed_a, std::uint8_t completed_b) {
    EXPECT_EQ(completed_a, completed_b);
    for (std::uint8_t f = 0; f < completed_a && f < completed_b; ++f) {
      const FrameResult& a = with_points.completed_frame(f);
      const FrameResult& b = hot.completed_frame(f);
      EXPECT_EQ(a.info.index, b.info.index);
      EXPECT_EQ(a.info.packets, b.info.packets);
      EXPECT_EQ(a.info.coverage_cdeg, b.info.coverage_cdeg);
      test::expect_same_moments(a.moments, b.moments);
      samples += a.moments.samples();
    }
  };
  PointBuffer<vlp16::kMaxReturnsPerPacket> buffer;
  for (const Datagram& d : datagrams) {
    buffer.clear();
    const DatagramOutcome a =
        with_points.process_datagram(d.bytes.data(), d.bytes.size(), d.host_time_us, &buffer);
    const DatagramOutcome b = hot.process_datagram(d.bytes.data(), d.bytes.size(), d.host_time_us);
    EXPECT_EQ(a.decoded, b.decoded);
    compare(a.frames_completed, b.frames_completed);
  }
  compare(with_points.flush(), hot.flush());
  return samples;
}

TEST(PipelinePaths, RecordingsGiveTheSameFramesWithAndWithoutAPointBuffer) {
  for (const char* name : {"rustlidar_strongest_2018.pcap", "veloview_strongest_20hz_first400.pcap",
                           "einride_strongest_400pkts.bin"}) {
    SCOPED_TRACE(name);
    std::vector<host::RecordedDatagram> recorded;
    std::string error;
    ASSERT_TRUE(host::read_recording(std::string(LIDARWX_TEST_DATA_DIR) + "/" + name,
                                     host::CaptureOptions{}, &recorded, &error))
        << error;
    std::vector<Datagram> datagrams;
    for (const host::RecordedDatagram& r : recorded) {
      datagrams.push_back({r.bytes, r.host_time_us});
    }
    EXPECT_GT(expect_same_frames_with_and_without_points(datagrams, DualCounting::paper), 100U);
  }
}

TEST(PipelinePaths, NearDualStreamGivesTheSameFramesWithAndWithoutAPointBuffer) {
  test::StreamSpec spec;
  spec.mode = ReturnMode::dual;
  spec.start_azimuth_cdeg = 30000.0;
  test::PacketStream stream(spec);
  Xorshift rng{12345U};
  // Ranges up to 26 m, so that many returns fall into the 20 m ROI and many just outside.
  const test::GroupFiller fill = varied_dual_filler(rng, 13000);
  std::vector<Datagram> datagrams;
  for (int i = 0; i < 400; ++i) {
    const test::Packet p = stream.next(fill);
    datagrams.push_back({std::vector<std::uint8_t>(p.begin(), p.end()), kNoHostTime});
  }
  for (const DualCounting counting : {DualCounting::paper, DualCounting::distinct}) {
    SCOPED_TRACE(static_cast<int>(counting));
    EXPECT_GT(expect_same_frames_with_and_without_points(datagrams, counting), 1000U);
  }
}

}  // namespace
}  // namespace lidarwx
