#include <gtest/gtest.h>

#include <cmath>

#include "lidarwx/trig_table.hpp"

namespace lidarwx {
namespace {

TEST(TrigTable, EveryCentiDegreeWithinHalfAnLsbOfLibm) {
  double worst = 0.0;
  for (std::uint32_t a = 0; a < kFullTurnCdeg; ++a) {
    const SinCos sc = sin_cos_cdeg(a);
    const double rad = static_cast<double>(a) * M_PI / 18000.0;
    worst = std::fmax(worst, std::fabs(sc.sin_q30 / static_cast<double>(kTrigOne) - std::sin(rad)));
    worst = std::fmax(worst, std::fabs(sc.cos_q30 / static_cast<double>(kTrigOne) - std::cos(rad)));
  }
  // Q1.30 rounding: 0.5 LSB = 4.66e-10, plus libm's own error (< 1e-16).
  EXPECT_LT(worst, 4.7e-10);
}

TEST(TrigTable, CardinalAnglesAreExact) {
  EXPECT_EQ(sin_cos_cdeg(0).sin_q30, 0);
  EXPECT_EQ(sin_cos_cdeg(0).cos_q30, kTrigOne);
  EXPECT_EQ(sin_cos_cdeg(9000).sin_q30, kTrigOne);
  EXPECT_EQ(sin_cos_cdeg(9000).cos_q30, 0);
  EXPECT_EQ(sin_cos_cdeg(18000).sin_q30, 0);
  EXPECT_EQ(sin_cos_cdeg(18000).cos_q30, -kTrigOne);
  EXPECT_EQ(sin_cos_cdeg(27000).sin_q30, -kTrigOne);
  EXPECT_EQ(sin_cos_cdeg(27000).cos_q30, 0);
}

TEST(TrigTable, AnglesOfAFullTurnOrMoreAreReduced) {
  EXPECT_EQ(sin_cos_cdeg(36000).sin_q30, sin_cos_cdeg(0).sin_q30);
  EXPECT_EQ(sin_cos_cdeg(36000 + 1234).cos_q30, sin_cos_cdeg(1234).cos_q30);
}

static_assert(sin_cos_cdeg(4500).sin_q30 == sin_cos_cdeg(4500).cos_q30,
              "the table is symmetric about 45 degrees");

}  // namespace
}  // namespace lidarwx
