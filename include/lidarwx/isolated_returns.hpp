// Isolated returns: ROI returns that no azimuth neighbour of the same laser confirms.
//
// A hard surface is seen by consecutive firings of a laser at nearly the same range; a
// raindrop or a fog return is drawn afresh for every firing. So a return with neither its
// previous nor its next firing (same laser, same echo set, inside the ROI) within
// kRangeToleranceMm is "isolated". The counts per range and intensity bin are the
// weather features of definition version 2 (docs/features.md). Surfaces on the vehicle or
// in the room are coherent and add little; mixed pixels along edges are not, and a near,
// dim edge looks like light rain (docs/model-card.md, the veloview recording).
//
// Streaming: one pending return per (echo set, laser) waits for its next firing, so each
// return is settled in O(1) and nothing is stored per frame. Memory: 2 x 32 x 8 bytes of
// pending returns and 72 bytes of counts. No heap, integer only.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lidarwx/point.hpp"

namespace lidarwx {

/// Echo sets: 0 = strongest (echo bit 1: every single-return point, and identical pairs),
/// 1 = a last return that differs from the strongest (dual mode only).
inline constexpr std::size_t kIsolationEchoSets = 2;
/// Range bins [0, 2) m, [2, 4) m, [4, inf) m times intensity bins 0, 1..2, >= 3.
inline constexpr std::size_t kIsolationRangeBins = 3;
inline constexpr std::size_t kIsolationIntensityBins = 3;
inline constexpr std::size_t kIsolationBins = kIsolationRangeBins * kIsolationIntensityBins;
inline constexpr std::uint32_t kIsolationRangeEdgeMm[2] = {2000, 4000};
inline constexpr std::uint8_t kIsolationIntensityEdge[2] = {1, 3};

struct IsolatedReturnCounts {
  /// count[set][range_bin * kIsolationIntensityBins + intensity_bin]
  std::array<std::array<std::uint32_t, kIsolationBins>, kIsolationEchoSets> count{};
};

class IsolatedReturnCounter {
 public:
  /// Two returns are azimuth neighbours when the later one is at most this far on (mod
  /// 360 deg). Not one firing step: a dark surface drops firings, and at 1200 rpm (0.4 deg
  /// a step) one dropped firing isolated each of its returns (the veloview recording's
  /// false alarms). Firings in between that return outside the ROI are not seen here, so
  /// a wide gap costs weather evidence only where two weather returns of one laser lie
  /// within the gap and 0.5 m of each other (measured: docs/features.md).
  static constexpr std::uint32_t kMaxNeighbourGapCdeg = 300;
  /// ... and confirm each other when their ranges differ by at most this.
  static constexpr std::uint32_t kRangeToleranceMm = 500;
  /// Laser index is taken modulo this (VLP-16: 16, HDL-32E: 32).
  static constexpr std::size_t kMaxLasers = 32;

  void reset() { *this = IsolatedReturnCounter{}; }

  /// Adds a point known to be inside the ROI, in firing order. Time: O(1).
  void add(const Point& p) {
    if ((p.echo & kEcho1) != 0U) {
      add_to_set<0>(p);
    } else if (p.echo == kEcho2) {
      add_to_set<1>(p);
    }
  }

  /// add() for a point whose echo bits are known when compiling (the decoder's hot path).
  template <std::uint8_t kEcho>
  void add_echo(const Point& p) {
    static_assert(kEcho == kEcho1 || kEcho == kEcho2 || kEcho == kEchoBoth, "echo bits");
    add_to_set<(kEcho & kEcho1) != 0U ? 0U : 1U>(p);
  }

  /// Counts of the frame so far, the returns still waiting for a neighbour settled as
  /// they stand (at frame end nothing follows them). Time: O(64).
  IsolatedReturnCounts counts() const;

 private:
  /// A laser's last return so far, waiting for its next firing. Before the first return of
  /// a frame it holds a "confirmed" return at kNoDistanceMm, which no real return (at most
  /// 131,070 mm) can confirm and which is never counted: the same as no return, without a
  /// third state to test on every return.
  static constexpr std::uint32_t kNoDistanceMm = 0x40000000U;
  struct Pending {
    std::uint32_t distance_mm = kNoDistanceMm;
    std::uint16_t azimuth_cdeg = 0;
    std::uint8_t bin = 0;          ///< its range and intensity bin, for when it is settled
    std::uint8_t unconfirmed = 0;  ///< 1 while no neighbour has confirmed it
  };

  /// range_bin * kIsolationIntensityBins + intensity_bin, without a branch.
  static std::uint8_t bin(std::uint32_t distance_mm, std::uint8_t intensity) {
    const unsigned r = (distance_mm >= kIsolationRangeEdgeMm[0] ? 1U : 0U) +
                       (distance_mm >= kIsolationRangeEdgeMm[1] ? 1U : 0U);
    const unsigned i = (intensity >= kIsolationIntensityEdge[0] ? 1U : 0U) +
                       (intensity >= kIsolationIntensityEdge[1] ? 1U : 0U);
    return static_cast<std::uint8_t>(r * kIsolationIntensityBins + i);
  }

  /// Branch-free: both tests are unsigned range checks and the count takes 0 or 1. A count
  /// cannot overflow: the counter is reset every frame, and a frame holds fewer than
  /// kMaxPacketsPerFrameLimit x 384 < 2^19 returns (a static_assert in sensor_pipeline.cpp).
  template <std::size_t kSet>
  void add_to_set(const Point& p) {
    constexpr std::uint32_t kTurn = 36000;
    Pending& previous = pending_[kSet][p.laser % kMaxLasers];
    // Azimuths are below one turn, so the gap modulo a turn needs one correction, not a
    // division: a later azimuth below the earlier one wraps past 2^32 and comes back.
    std::uint32_t gap = std::uint32_t{p.azimuth_cdeg} - previous.azimuth_cdeg;
    gap = gap >= kTurn ? gap + kTurn : gap;
    // |a - b| <= t  <=>  a - b + t in [0, 2t], one unsigned comparison (both below 2^31).
    const bool near =
        p.distance_mm - previous.distance_mm + kRangeToleranceMm <= 2U * kRangeToleranceMm;
    const unsigned confirmed = (gap <= kMaxNeighbourGapCdeg ? 1U : 0U) & (near ? 1U : 0U);
    // Not confirmed by this firing either: the previous return is settled as isolated.
    counts_.count[kSet][previous.bin] += previous.unconfirmed & (confirmed ^ 1U);
    previous.distance_mm = p.distance_mm;
    previous.azimuth_cdeg = p.azimuth_cdeg;
    previous.bin = bin(p.distance_mm, p.intensity);
    previous.unconfirmed = static_cast<std::uint8_t>(confirmed ^ 1U);
  }

  std::array<std::array<Pending, kMaxLasers>, kIsolationEchoSets> pending_{};
  IsolatedReturnCounts counts_{};
};

}  // namespace lidarwx
