// Point clouds of other sensors resampled onto the VLP-16 (docs/convert.md): beam and
// firing assignment, the tolerance, one source beam per firing, dual pairs, framing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/sim/cloud_resampler.hpp"
#include "lidarwx/sim/packet_writer.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// A point at this range, Velodyne azimuth (clockwise from +x) and elevation, seen from
/// the origin plus a vertical offset (the laser's own origin for an exact round trip).
CloudPoint at(double range, double azimuth_deg, double elevation_deg, double intensity,
              double z_origin = 0.0) {
  const double rho = range * std::cos(elevation_deg * kDegToRad);
  return {rho * std::cos(azimuth_deg * kDegToRad), -rho * std::sin(azimuth_deg * kDegToRad),
          z_origin + range * std::sin(elevation_deg * kDegToRad), intensity};
}

struct Echo {
  std::uint8_t laser;
  double azimuth_deg;
  double range_m;
  double intensity;
};

/// Every echo the resampler writes, with its firing's laser and azimuth.
std::vector<Echo> resample(const std::vector<std::vector<CloudPoint>>& frames,
                           ResampleConfig config = {}, ResampleStats* total = nullptr) {
  std::vector<Echo> out;
  CloudResampler r(config, [&out](const FiringGroup& g) {
    for (const Firing& f : g.firings) {
      for (std::size_t e = 0; e < f.count; ++e) {
        out.push_back({f.laser, f.azimuth_deg, f.echoes[e].range_m, f.echoes[e].intensity});
      }
    }
    return true;
  });
  for (const auto& cloud : frames) {
    ResampleStats s;
    EXPECT_TRUE(r.add_frame(cloud, &s));
    if (total != nullptr) *total += s;
  }
  EXPECT_TRUE(r.finish());
  return out;
}

double angle_between(double a, double b) { return std::fabs(std::remainder(a - b, 360.0)); }

/// Packet channel of the laser at this elevation.
std::uint8_t laser_at(int elevation_deg) {
  for (std::uint8_t k = 0; k < 16; ++k) {
    if (kVlp16Geometry.elevation_cdeg[k] == elevation_deg * 100) return k;
  }
  ADD_FAILURE() << "no VLP-16 laser at " << elevation_deg;
  return 0;
}

TEST(CloudResampler, APointLandsOnItsLaserAndTheNearestFiring) {
  // 600 rpm: a laser fires every 0.199 deg on average, its firings 0.19..0.22 deg apart
  // (whole centi-degrees), so the nearest firing is at most 0.11 deg away.
  const std::vector<CloudPoint> cloud = {at(12.0, 37.31, -15.0, 100.0), at(25.0, 250.0, 7.0, 30.0),
                                         at(5.0, 179.95, 1.0, 255.0)};
  ResampleStats s;
  const std::vector<Echo> echoes = resample({cloud}, {}, &s);
  ASSERT_EQ(echoes.size(), 3U);
  EXPECT_EQ(s.kept, 3U);
  const int elevations[3] = {-15, 7, 1};
  for (std::size_t i = 0; i < 3; ++i) {
    const double az = std::atan2(-cloud[i].y, cloud[i].x) / kDegToRad;
    const auto match = std::find_if(echoes.begin(), echoes.end(), [&](const Echo& e) {
      return e.laser == laser_at(elevations[i]);
    });
    ASSERT_NE(match, echoes.end()) << i;
    EXPECT_LE(angle_between(match->azimuth_deg, az), 0.115) << i;
    // Range from the laser's origin (offset of up to 11 mm), so within a centimetre.
    EXPECT_NEAR(match->range_m, std::hypot(std::hypot(cloud[i].x, cloud[i].y), cloud[i].z), 0.012);
    EXPECT_NEAR(match->intensity, cloud[i].intensity, 1e-9);
  }
}

TEST(CloudResampler, PointsBetweenBeamsBeyondTheToleranceAreDropped) {
  ResampleConfig c;
  c.elevation_tolerance_deg = 0.4;
  // +1.35 is 0.35 deg off the +1 laser (kept); +1.45 and 0.0 are not (dropped); -16 is
  // outside the field of view; 0.5 m and 140 m are outside the range limits.
  const std::vector<CloudPoint> cloud = {at(10.0, 10.0, 1.35, 50.0), at(10.0, 20.0, 1.45, 50.0),
                                         at(10.0, 30.0, 0.0, 50.0),  at(10.0, 40.0, -16.0, 50.0),
                                         at(0.5, 50.0, 3.0, 50.0),   at(140.0, 60.0, 3.0, 50.0)};
  ResampleStats s;
  const std::vector<Echo> echoes = resample({cloud}, c, &s);
  ASSERT_EQ(echoes.size(), 1U);
  EXPECT_EQ(echoes[0].laser, laser_at(1));
  EXPECT_LE(angle_between(echoes[0].azimuth_deg, 10.0), 0.115);
  EXPECT_EQ(s.between_beams, 3U);
  EXPECT_EQ(s.out_of_range, 2U);
  // A looser tolerance takes the 1.45 deg point too.
  c.elevation_tolerance_deg = 0.5;
  EXPECT_EQ(resample({cloud}, c).size(), 2U);
}

TEST(CloudResampler, AFiringKeepsOneSourceBeamAndItsPointNearestInAzimuth) {
  // Two source beams 0.5 deg apart both within 0.4 deg of the +3 laser, and a second point
  // of the nearer beam 0.05 deg farther round: the firing keeps the nearer beam's point
  // nearest to the firing's azimuth, as a VLP-16 beam would see one surface.
  std::vector<CloudPoint> cloud = {at(20.0, 90.0, 3.3, 10.0), at(8.0, 90.0, 2.8, 20.0)};
  const std::vector<Echo> first = resample({cloud});
  ASSERT_EQ(first.size(), 1U);
  EXPECT_NEAR(first[0].range_m, 8.0, 0.012);  // the 2.8 deg beam is 0.2 deg off, 3.3 is 0.3
  const double firing_az = first[0].azimuth_deg;
  cloud = {at(8.0, firing_az + 0.06, 2.8, 20.0), at(9.0, firing_az + 0.01, 2.8, 20.0),
           at(20.0, firing_az, 3.3, 10.0)};
  ResampleStats s;
  const std::vector<Echo> second = resample({cloud}, {}, &s);
  ASSERT_EQ(second.size(), 1U);
  EXPECT_NEAR(second[0].range_m, 9.0, 0.012);
  EXPECT_EQ(s.other_beam, 2U);
}

TEST(CloudResampler, ASparePointOfTheBeamFillsAnEmptyNeighbouringFiring) {
  // Two neighbouring firings of the +3 laser, found by probing.
  const double a1 = resample({{at(8.0, 90.0, 3.0, 20.0)}}).at(0).azimuth_deg;
  const double a2 = resample({{at(8.0, a1 + 0.2, 3.0, 20.0)}}).at(0).azimuth_deg;
  ASSERT_GT(a2, a1);
  const double gap = a2 - a1;
  // A point on the first firing and one of the same beam just short of halfway: both are
  // nearest to the first firing, and the second one fills the empty second firing.
  ResampleStats s;
  std::vector<Echo> echoes =
      resample({{at(8.0, a1, 3.0, 20.0), at(9.0, a1 + 0.49 * gap, 3.0, 20.0)}}, {}, &s);
  ASSERT_EQ(echoes.size(), 2U);
  EXPECT_EQ(s.filled, 1U);
  EXPECT_DOUBLE_EQ(echoes[1].azimuth_deg, a2);
  EXPECT_NEAR(echoes[1].range_m, 9.0, 0.012);
  // Not when the spare point is far from the empty firing (0.7 of the gap), nor when it
  // belongs to another source beam (0.4 deg off the kept one).
  s = {};
  echoes = resample({{at(8.0, a1, 3.0, 20.0), at(9.0, a1 + 0.3 * gap, 3.0, 20.0)}}, {}, &s);
  EXPECT_EQ(echoes.size(), 1U);
  EXPECT_EQ(s.other_beam, 1U);
  echoes = resample({{at(8.0, a1, 2.9, 20.0), at(9.0, a1 + 0.49 * gap, 3.3, 20.0)}});
  EXPECT_EQ(echoes.size(), 1U);
}

TEST(CloudResampler, EchoesOfOneRayBecomeADualPairStrongestAndLast) {
  // A dual-return input: two echoes on one ray (a near bright one and a far dim one) and a
  // single echo elsewhere. Dual output: last = the far echo, strongest = the near one; the
  // single echo is an identical pair (decoded once as "both").
  const std::vector<CloudPoint> cloud = {at(10.0, 45.0, -1.0, 200.0), at(30.0, 45.0, -1.0, 50.0),
                                         at(15.0, 300.0, 5.0, 80.0)};
  std::vector<test::Packet> packets;
  PacketWriter writer(vlp16::ReturnMode::dual, static_cast<std::uint8_t>(vlp16::ProductId::vlp16),
                      [&packets](const std::uint8_t* p, std::size_t n, double) {
                        test::Packet packet{};
                        std::copy(p, p + n, packet.begin());
                        packets.push_back(packet);
                        return true;
                      });
  CloudResampler r({}, [&writer](const FiringGroup& g) { return writer.add(g); });
  ASSERT_TRUE(r.add_frame(cloud, nullptr));
  ASSERT_TRUE(r.finish());
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
  const test::RunOutput out = test::run_packets(pipeline, packets, true);
  std::vector<Point> points;
  for (const auto& f : out.frame_points) points.insert(points.end(), f.begin(), f.end());
  ASSERT_EQ(points.size(), 3U);
  int strongest = 0, last = 0, both = 0;
  for (const Point& p : points) {
    if (p.echo == kEcho1) {
      ++strongest;
      EXPECT_EQ(p.distance_mm, 10000U);
      EXPECT_EQ(p.intensity, 200U);
    } else if (p.echo == kEcho2) {
      ++last;
      EXPECT_EQ(p.distance_mm, 30000U);
    } else {
      ++both;
      EXPECT_EQ(p.laser, laser_at(5));
    }
  }
  EXPECT_EQ(strongest, 1);
  EXPECT_EQ(last, 1);
  EXPECT_EQ(both, 1);
}

TEST(CloudResampler, EveryCloudIsOneCompleteFrameWithItsOwnPoints) {
  // Three clouds, each a ring of points all the way round; cloud i at range 10 + i. The
  // decoder must cut exactly three complete frames, frame i+1 holding cloud i only (frame 0
  // is the 1-degree lead-in, the last one the empty lead-out).
  for (const double rpm : {300.0, 600.0, 1200.0}) {
    std::vector<std::vector<CloudPoint>> clouds(3);
    for (std::size_t i = 0; i < clouds.size(); ++i) {
      for (int a = 0; a < 3600; ++a) {
        clouds[i].push_back(at(10.0 + static_cast<double>(i), a * 0.1, -3.0, 40.0));
      }
    }
    ResampleConfig c;
    c.rpm = rpm;
    std::vector<test::Packet> packets;
    PacketWriter writer(vlp16::ReturnMode::strongest,
                        static_cast<std::uint8_t>(vlp16::ProductId::vlp16),
                        [&packets](const std::uint8_t* p, std::size_t n, double) {
                          test::Packet packet{};
                          std::copy(p, p + n, packet.begin());
                          packets.push_back(packet);
                          return true;
                        });
    CloudResampler r(c, [&writer](const FiringGroup& g) { return writer.add(g); });
    ResampleStats s;
    for (const auto& cloud : clouds) ASSERT_TRUE(r.add_frame(cloud, &s));
    ASSERT_TRUE(r.finish());
    static SensorPipeline pipeline;
    ASSERT_EQ(pipeline.configure(PipelineConfig{}), Status::ok);
    const test::RunOutput out = test::run_packets(pipeline, packets, true);
    std::vector<std::uint32_t> complete;
    for (const FrameResult& f : out.frames) {
      if (f.info.complete) complete.push_back(f.info.index);
    }
    ASSERT_EQ(complete, (std::vector<std::uint32_t>{1, 2, 3})) << rpm;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::vector<Point>& pts = out.frame_points.at(i + 1);
      // A laser fires 36000 / (cdeg per firing) times a turn: at most one echo each, and
      // with 0.1 deg source spacing every firing finds a point (0.2 deg apart at 600 rpm).
      const double firings = 60.0 / rpm / (vlp16::kBlockNs * 1e-9) * 2.0;
      EXPECT_NEAR(static_cast<double>(pts.size()), std::min(firings, 3600.0), firings * 0.01) << rpm;
      for (const Point& p : pts) {
        ASSERT_EQ(p.distance_mm, static_cast<std::uint32_t>(std::lround((10.0 + static_cast<double>(i)) * 1000.0)))
            << "frame " << i + 1 << " at " << rpm << " rpm";
      }
    }
  }
}

TEST(CloudResampler, SensorOffsetIntensityScaleAndBadConfigs) {
  ResampleConfig c;
  c.sensor_z_m = 1.73;  // KITTI: the velodyne frame's origin; here a cloud 1.73 m lower
  c.intensity_max = 1.0;
  const std::vector<CloudPoint> cloud = {at(20.0, 0.0, 9.0, 0.5, 1.73), at(20.0, 5.0, 9.0, 1.7, 1.73)};
  ResampleStats s;
  const std::vector<Echo> echoes = resample({cloud}, c, &s);
  ASSERT_EQ(echoes.size(), 2U);
  EXPECT_EQ(echoes[0].laser, laser_at(9));
  EXPECT_DOUBLE_EQ(echoes[0].intensity, 127.5);
  EXPECT_DOUBLE_EQ(echoes[1].intensity, 255.0);
  EXPECT_EQ(s.intensity_clamped, 1U);

  PointCloud kitti;
  kitti.format = CloudFormat::kitti_bin;
  EXPECT_EQ(default_intensity_max(kitti), 1.0);
  PointCloud csv;
  csv.format = CloudFormat::csv;
  csv.points = {{1, 0, 0, 0.2}, {1, 0, 0, 0.9}};
  EXPECT_EQ(default_intensity_max(csv), 1.0);
  csv.points.push_back({1, 0, 0, 3.0});
  EXPECT_EQ(default_intensity_max(csv), 255.0);

  std::string error;
  ResampleConfig bad;
  bad.rpm = 200.0;
  EXPECT_FALSE(validate(bad, &error));
  EXPECT_NE(error.find("rpm"), std::string::npos);
  bad = {};
  bad.elevation_tolerance_deg = 1.5;
  EXPECT_FALSE(validate(bad, &error));
  bad = {};
  bad.intensity_max = 0.0;
  EXPECT_FALSE(validate(bad, &error));
  bad = {};
  bad.min_range_m = 50.0;
  bad.max_range_m = 40.0;
  EXPECT_FALSE(validate(bad, &error));
  EXPECT_THROW(CloudResampler(bad, [](const FiringGroup&) { return true; }), std::invalid_argument);
}

}  // namespace
}  // namespace lidarwx::sim
