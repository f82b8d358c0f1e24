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

// The compact scheme (LIDARWX_COMPACT_TRIG) against the full table, at run time, whichever
// of the two this build's sin_cos_cdeg uses.
TEST(TrigTable, CompactSchemeEqualsTheFullTableForEveryAngle) {
  for (std::uint32_t k = 0; k <= 9000; ++k) {
    ASSERT_EQ(detail::compact_quarter_sine(k), detail::kQuarterSine[k]) << "entry " << k;
  }
  for (std::uint32_t a = 0; a < 2 * kFullTurnCdeg; ++a) {
    const SinCos full = sin_cos_cdeg_full_table(a);
    const SinCos compact = sin_cos_cdeg_compact(a);
    ASSERT_EQ(compact.sin_q30, full.sin_q30) << "angle " << a;
    ASSERT_EQ(compact.cos_q30, full.cos_q30) << "angle " << a;
    ASSERT_EQ(sin_cos_cdeg(a).sin_q30, full.sin_q30) << "angle " << a;
    ASSERT_EQ(sin_cos_cdeg(a).cos_q30, full.cos_q30) << "angle " << a;
  }
  const SinCos top = sin_cos_cdeg_compact(0xFFFFFFFFU);
  EXPECT_EQ(top.sin_q30, sin_cos_cdeg_full_table(0xFFFFFFFFU).sin_q30);
  EXPECT_EQ(top.cos_q30, sin_cos_cdeg_full_table(0xFFFFFFFFU).cos_q30);
}

TEST(TrigTable, CompactSchemeIsSelectedByTheBuildOption) {
#if defined(LIDARWX_COMPACT_TRIG)
  EXPECT_TRUE(kCompactTrig);
#else
  EXPECT_FALSE(kCompactTrig);
#endif
}

static_assert(sin_cos_cdeg_compact(4500).sin_q30 == sin_cos_cdeg_full_table(4500).sin_q30);
static_assert(sin_cos_cdeg_compact(31234).cos_q30 == sin_cos_cdeg_full_table(31234).cos_q30);

static_assert(sin_cos_cdeg(4500).sin_q30 == sin_cos_cdeg(4500).cos_q30,
              "the table is symmetric about 45 degrees");

}  // namespace
}  // namespace lidarwx
