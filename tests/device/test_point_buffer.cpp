#include <gtest/gtest.h>

#include "lidarwx/point_buffer.hpp"

namespace lidarwx {
namespace {

std::size_t fill(PointBufferBase& buffer, std::size_t n) {
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Point p{};
    p.x_mm = static_cast<std::int32_t>(i);
    if (buffer.push(p) == Status::ok) {
      ++accepted;
    }
  }
  return accepted;
}

TEST(PointBuffer, RefusesAndCountsWhenFull) {
  PointBuffer<4> buffer;
  EXPECT_EQ(fill(buffer, 7), 4U);
  EXPECT_TRUE(buffer.full());
  EXPECT_EQ(buffer.size(), 4U);
  EXPECT_EQ(buffer.refused(), 3U);
  EXPECT_EQ(buffer[3].x_mm, 3);  // the early points were kept, the late ones refused
}

TEST(PointBuffer, ClearKeepsTheRefusalCount) {
  PointBuffer<2> buffer;
  fill(buffer, 3);
  buffer.clear();
  EXPECT_TRUE(buffer.empty());
  EXPECT_EQ(buffer.refused(), 1U);
  EXPECT_EQ(fill(buffer, 2), 2U);
}

TEST(PointBuffer, AlgorithmsSeeTheCapacityThroughTheBase) {
  PointBuffer<3> small;
  PointBuffer<300> large;
  PointBufferBase& a = small;
  PointBufferBase& b = large;
  EXPECT_EQ(a.capacity(), 3U);
  EXPECT_EQ(b.capacity(), 300U);
  EXPECT_EQ(fill(b, 10), 10U);
  std::int64_t sum = 0;
  for (const Point& p : b) {
    sum += p.x_mm;
  }
  EXPECT_EQ(sum, 45);
}

}  // namespace
}  // namespace lidarwx
