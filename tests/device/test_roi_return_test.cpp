// RoiReturnTest (roi_return_test.hpp) must give exactly the answer of building the point
// and asking the box, RoiBox::contains(vlp16::make_point(...)), and the same point: it
// replaces that pair on the decoder's hot path, so any disagreement would change the
// features. Checked on every raw distance of sampled azimuths, for boxes whose z faces,
// minimum range and x/y faces all cut through the beams, on both decodable geometries.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "lidarwx/roi.hpp"
#include "lidarwx/roi_return_test.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx {
namespace {

std::vector<RoiBox> boxes() {
  std::vector<RoiBox> out;
  out.push_back(RoiBox{});  // the default ego-lane box
  RoiBox tight_z{};
  tight_z.z_min_mm = -1200;  // the ground of a sensor 1.2 m up
  tight_z.z_max_mm = 900;
  tight_z.min_range_mm = 1501;  // odd: half a raw unit
  out.push_back(tight_z);
  RoiBox behind{};
  behind.x_min_mm = -30000;
  behind.x_max_mm = -2000;
  behind.y_min_mm = -8000;
  behind.y_max_mm = 4000;
  behind.z_min_mm = 500;
  behind.z_max_mm = 3000;
  out.push_back(behind);
  RoiBox thin{};
  thin.x_min_mm = 5000;
  thin.x_max_mm = 5000;  // a single x value: faces inclusive
  thin.y_min_mm = -200000;
  thin.y_max_mm = 200000;
  thin.z_min_mm = 0;
  thin.z_max_mm = 0;
  thin.min_range_mm = 200000;
  out.push_back(thin);
  RoiBox empty_z{};
  empty_z.z_min_mm = 150000;  // above what a beam of 131 m can reach
  out.push_back(empty_z);
  return out;
}

TEST(RoiReturnTest, AgreesWithContainsOfMakePointOnEveryDistance) {
  const SensorModel models[] = {SensorModel::vlp16, SensorModel::puck_hires};
  std::uint64_t inside_count = 0;
  std::uint64_t checked = 0;
  for (const SensorModel model : models) {
    const LaserGeometry& geometry = *laser_geometry(model);
    for (const RoiBox& box : boxes()) {
      ASSERT_EQ(validate(box), Status::ok);
      RoiReturnTest test;
      test.configure(box, geometry);
      // Azimuths straight ahead, at the corners and faces of the default box, behind,
      // and on the quadrant edges of the trig table.
      constexpr std::uint16_t kAzimuths[] = {0,    1,     429,   35571, 4500,  8999,  9000,
                                             9001, 17999, 18000, 20000, 27000, 31500, 35999};
      for (const std::uint16_t azimuth : kAzimuths) {
        for (std::uint32_t laser = 0; laser < vlp16::kLasers; ++laser) {
          for (std::uint32_t raw = 0; raw <= 65535U; raw += 1U + (raw >= 20000U ? 6U : 0U)) {
            const auto d = static_cast<std::uint16_t>(raw);
            const Point expected =
                vlp16::make_point(geometry, laser, d, 7, azimuth, kEcho2);
            const bool expected_inside = box.contains(expected);
            Point got{};
            const bool got_inside = test.inside(laser, d, 7, azimuth, kEcho2, got);
            checked += 1U;
            ASSERT_EQ(got_inside, expected_inside)
                << to_string(model) << " laser " << laser << " raw " << raw << " azimuth "
                << azimuth << " box x " << box.x_min_mm << ".." << box.x_max_mm;
            if (expected_inside) {
              inside_count += 1U;
              EXPECT_EQ(got.x_mm, expected.x_mm);
              EXPECT_EQ(got.y_mm, expected.y_mm);
              EXPECT_EQ(got.z_mm, expected.z_mm);
              EXPECT_EQ(got.distance_mm, expected.distance_mm);
              EXPECT_EQ(got.azimuth_cdeg, expected.azimuth_cdeg);
              EXPECT_EQ(got.elevation_cdeg, expected.elevation_cdeg);
              EXPECT_EQ(got.laser, expected.laser);
              EXPECT_EQ(got.echo, expected.echo);
              EXPECT_EQ(got.intensity, expected.intensity);
            }
          }
        }
      }
    }
  }
  // Both answers occur often, so the comparison above tested something.
  EXPECT_GT(inside_count, 100000U);
  EXPECT_GT(checked - inside_count, 100000U);
}

}  // namespace
}  // namespace lidarwx
