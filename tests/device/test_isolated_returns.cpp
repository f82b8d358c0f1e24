// IsolatedReturnCounter: which ROI returns count as isolated, and in which bin.
#include <gtest/gtest.h>

#include "lidarwx/isolated_returns.hpp"

namespace lidarwx {
namespace {

Point at(std::uint8_t laser, std::uint16_t azimuth_cdeg, std::uint32_t distance_mm,
         std::uint8_t intensity = 10, std::uint8_t echo = kEcho1) {
  Point p{};
  p.laser = laser;
  p.azimuth_cdeg = azimuth_cdeg;
  p.distance_mm = distance_mm;
  p.intensity = intensity;
  p.echo = echo;
  return p;
}

std::uint32_t total(const IsolatedReturnCounts& c, std::size_t set) {
  std::uint32_t n = 0;
  for (const std::uint32_t v : c.count[set]) n += v;
  return n;
}

TEST(IsolatedReturns, AWallIsConfirmedAndADropInFrontOfItIsIsolated) {
  IsolatedReturnCounter counter;
  // One laser sweeping a wall at 10 m, 20 cdeg per firing, with one firing that sees a
  // drop at 1.5 m (intensity 1) instead.
  for (std::uint16_t k = 0; k < 20; ++k) {
    const bool drop = k == 7;
    counter.add(at(3, static_cast<std::uint16_t>(100 + 20 * k), drop ? 1500 : 10000 + 10 * k,
                   drop ? 1 : 40));
  }
  const IsolatedReturnCounts c = counter.counts();
  EXPECT_EQ(total(c, 0), 1U);
  EXPECT_EQ(c.count[0][0 * 3 + 1], 1U);  // < 2 m, intensity 1..2
  EXPECT_EQ(total(c, 1), 0U);
}

TEST(IsolatedReturns, NeighboursMustBeWithinTheRangeToleranceAndTheAzimuthGap) {
  const std::uint32_t tol = IsolatedReturnCounter::kRangeToleranceMm;
  const std::uint32_t gap = IsolatedReturnCounter::kMaxNeighbourGapCdeg;
  struct Case {
    std::uint16_t second_azimuth;
    std::uint32_t second_distance;
    std::uint32_t isolated;
  };
  const Case cases[] = {
      {static_cast<std::uint16_t>(1000 + gap), 5000 + tol, 0},  // both limits inclusive
      {static_cast<std::uint16_t>(1000 + gap), 5000 + tol + 2, 2},
      {static_cast<std::uint16_t>(1000 + gap + 1), 5000, 2},
      {static_cast<std::uint16_t>(1000 + 20), 5000 - tol, 0},
  };
  for (const Case& k : cases) {
    IsolatedReturnCounter counter;
    counter.add(at(0, 1000, 5000));
    counter.add(at(0, k.second_azimuth, k.second_distance));
    EXPECT_EQ(total(counter.counts(), 0), k.isolated) << k.second_azimuth << " " << k.second_distance;
  }
}

TEST(IsolatedReturns, LasersAndEchoSetsAreSeparateRows) {
  IsolatedReturnCounter counter;
  // Same range and azimuth step, but alternating lasers: no laser sees a neighbour.
  counter.add(at(0, 1000, 5000));
  counter.add(at(1, 1020, 5000));
  // Echo 1 then a differing last return at the same place: not each other's neighbours.
  counter.add(at(2, 1000, 5000, 10, kEcho1));
  counter.add(at(2, 1020, 5000, 10, kEcho2));
  // An identical pair belongs to the strongest set and confirms echo 1 of the next firing.
  counter.add(at(4, 1000, 5000, 10, kEchoBoth));
  counter.add(at(4, 1020, 5100, 10, kEcho1));
  const IsolatedReturnCounts c = counter.counts();
  EXPECT_EQ(total(c, 0), 3U);  // laser 0, laser 1, laser 2 echo 1
  EXPECT_EQ(total(c, 1), 1U);  // laser 2 last
}

TEST(IsolatedReturns, TheAzimuthGapWrapsAtFullTurn) {
  IsolatedReturnCounter counter;
  counter.add(at(5, 35990, 8000));
  counter.add(at(5, 10, 8000));  // 20 cdeg later, across 0
  EXPECT_EQ(total(counter.counts(), 0), 0U);
}

TEST(IsolatedReturns, BinEdgesFollowTheDocumentedRangesAndIntensities) {
  struct Case {
    std::uint32_t distance_mm;
    std::uint8_t intensity;
    std::size_t bin;
  };
  const Case cases[] = {{1998, 0, 0}, {1998, 1, 1}, {1998, 2, 1}, {1998, 3, 2},
                        {2000, 0, 3}, {3998, 255, 5}, {4000, 2, 7}, {130000, 3, 8}};
  for (const Case& k : cases) {
    IsolatedReturnCounter counter;
    counter.add(at(0, 0, k.distance_mm, k.intensity));
    const IsolatedReturnCounts c = counter.counts();
    EXPECT_EQ(total(c, 0), 1U);
    EXPECT_EQ(c.count[0][k.bin], 1U) << k.distance_mm << " " << int{k.intensity};
  }
}

TEST(IsolatedReturns, CountsAreReadableMidFrameAndResetClearsThem) {
  IsolatedReturnCounter counter;
  counter.add(at(0, 0, 3000, 0));
  EXPECT_EQ(counter.counts().count[0][3], 1U);  // pending, settled by counts()
  counter.add(at(0, 20, 3000, 0));              // now confirmed by its neighbour
  EXPECT_EQ(total(counter.counts(), 0), 0U);
  counter.add(at(0, 500, 3000, 0));             // far on: a new isolated return
  EXPECT_EQ(total(counter.counts(), 0), 1U);
  counter.reset();
  EXPECT_EQ(total(counter.counts(), 0), 0U);
}

}  // namespace
}  // namespace lidarwx
