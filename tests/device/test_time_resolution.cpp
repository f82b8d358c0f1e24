#include <gtest/gtest.h>

#include "lidarwx/time_resolution.hpp"

namespace lidarwx {
namespace {

constexpr std::int64_t kHour = 3600000000LL;

TEST(TimeResolution, PicksTheHourNearestTheHostClock) {
  const std::int64_t hour = 480000 * kHour;  // some hour in 2024
  EXPECT_EQ(resolve_packet_time(1000, hour + 2000), hour + 1000);
  // Packet stamped just before the hour, host already past it: previous hour.
  EXPECT_EQ(resolve_packet_time(3599999000U, hour + 500), hour - 1000);
  // Packet stamped just after the hour, host still before it: next hour.
  EXPECT_EQ(resolve_packet_time(1000, hour - 500), hour + 1000);
}

TEST(TimeResolution, WithoutHostTimeTheStampIsUsedAsIs) {
  EXPECT_EQ(resolve_packet_time(123456789U, kNoHostTime), 123456789);
}

TEST(TimeResolution, NegativeHostTimesUseTheFlooredHour) {
  EXPECT_EQ(resolve_packet_time(1000, -kHour + 2000), -kHour + 1000);
}

}  // namespace
}  // namespace lidarwx
