// Whole-revolution statistics of every firing, not only the ROI's: how much the air
// attenuates (the share of firings without any return per elevation band, where the
// returns end) and the frame's own intensity reference (the median intensity of its
// returns at 5..40 m). Fog removes far hard targets and empties firings; a sensor's
// intensity calibration scales the ROI and the reference alike, so their ratio survives it
// (docs/features.md, "Whole-revolution features").
//
// Streaming: one pass over the 32 records of each azimuth group, the strongest return of a
// firing only (the single return in single-return modes; the last if a dual firing has no
// strongest). Integer counts in fixed
// histograms, no heap; summary() reduces them at frame end in O(bins).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lidarwx/sensor_model.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx {

/// Elevation bands of the lasers: below -8 deg, -8..0, 0..8, 8 and above (VLP-16: four
/// lasers each). A resampled 32-beam cloud has no returns above +10.67 deg: only band 3.
inline constexpr std::size_t kElevationBands = 4;
inline constexpr std::int16_t kElevationBandEdgeCdeg[kElevationBands - 1] = {-800, 0, 800};
/// Range histogram of the strongest returns: 1 m bins (500 raw units of 2 mm).
inline constexpr std::uint16_t kRangeBinRaw = 500;
inline constexpr std::size_t kRangeBins = 65535U / kRangeBinRaw + 1U;  // 132
/// Returns that form the intensity reference: 5 m to 40 m along the beam (inclusive),
/// beyond the near clutter of the vehicle and the mixed pixels, within every sensor's reach.
inline constexpr std::uint16_t kReferenceMinRaw = 2500;
inline constexpr std::uint16_t kReferenceMaxRaw = 20000;
/// Range thresholds of the far-return shares, in whole range bins (m).
inline constexpr std::uint16_t kFarBinsM[2] = {20, 40};

/// The integer reduction of one revolution that compute_features() turns into features.
struct RevolutionSummary {
  std::array<std::uint32_t, kElevationBands> firings{};  ///< firings per band
  std::array<std::uint32_t, kElevationBands> empty{};    ///< of them without any return
  std::uint32_t returns = 0;                             ///< firings with a strongest return
  std::array<std::uint32_t, 2> far{};                    ///< of them at >= 20 m and >= 40 m
  /// Range percentiles (nearest rank) as the range bin index (m, lower edge); valid when
  /// returns > 0.
  std::uint16_t range_p50_bin = 0;
  std::uint16_t range_p90_bin = 0;
  /// Reference returns (5..40 m), the intensity byte holding their median, and the
  /// reference returns below that byte and at it: the median interpolated inside its bin
  /// (byte v spanning [v - 0.5, v + 0.5)) is v - 0.5 + (n / 2 - below) / at.
  std::uint32_t reference_returns = 0;
  std::uint32_t reference_median_byte = 0;
  std::uint32_t reference_below = 0;
  std::uint32_t reference_at = 0;
};

/// distance_raw / kRangeBinRaw as one 64-bit product and a shift (the compiler's division
/// by the constant narrows and widens around its product); exact for every 16-bit
/// distance, which the static_assert below checks at compile time.
constexpr std::uint32_t range_bin(std::uint32_t distance_raw) {
  constexpr unsigned kShift = 26;
  constexpr std::uint64_t kMultiplier =
      ((std::uint64_t{1} << kShift) + kRangeBinRaw - 1U) / kRangeBinRaw;
  return static_cast<std::uint32_t>((std::uint64_t{distance_raw} * kMultiplier) >> kShift);
}

namespace detail {
constexpr bool range_bin_is_exact() {
  for (std::uint32_t d = 0; d <= 65535U; ++d) {
    if (range_bin(d) != d / kRangeBinRaw) {
      return false;
    }
  }
  return true;
}
}  // namespace detail
static_assert(detail::range_bin_is_exact(), "range_bin() must equal distance_raw / kRangeBinRaw");

class RevolutionReturns {
 public:
  /// The band of each laser for this geometry. Call on configure and when the sensor
  /// model changes. Time: O(16).
  void configure(const LaserGeometry& geometry);
  /// Clears the counts, keeps the bands.
  void reset();

  /// One azimuth group: `first_record` is record 0 of its block (single-return modes) or
  /// of the last-return block of its dual pair (the strongest block follows it).
  /// Time: O(32), integer. The decoder's hot path calls begin_group() and add_firing()
  /// itself, inside its own pass over the records, so each record is read once.
  void add_group(const std::uint8_t* first_record, bool dual) {
    begin_group();
    const std::uint8_t* rec = first_record;
    const std::size_t strongest_offset = dual ? vlp16::kBlockSize : 0U;
    for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k, rec += vlp16::kRecordSize) {
      const std::uint8_t* s = rec + strongest_offset;
      const std::uint16_t ds = vlp16::read_u16(s);
      // Dual: a last return without a strongest one still is a return.
      const bool use_last = ds == 0U;
      add_firing(k, use_last ? vlp16::read_u16(rec) : ds, use_last ? rec[2] : s[2]);
    }
  }

  /// Counts the next azimuth group (two firings of each laser).
  void begin_group() { groups_ += 1U; }

  /// One firing: record k (0..31) of the group, its strongest return's raw distance and
  /// intensity (the last return's if it has no strongest; distance 0: no return at all).
  /// Branch-free: a firing without a return lands in range bin 0 too (summary() takes the
  /// empties out again) and an intensity outside the reference ranges in a spare bin.
  /// Time: O(1), about a dozen instructions.
  void add_firing(std::size_t record, std::uint16_t distance_raw, std::uint8_t intensity) {
    const std::uint32_t d = distance_raw;
    empty_per_laser_[record & (vlp16::kLasers - 1U)] += d == 0U ? 1U : 0U;
    range_histogram_[range_bin(d)] += 1U;
    const bool reference = d - kReferenceMinRaw <= kReferenceMaxRaw - kReferenceMinRaw;
    intensity_histogram_[reference ? intensity : kNotReference] += 1U;
  }

  /// The frame so far. Time: O(kRangeBins + 256).
  RevolutionSummary summary() const;

 private:
  std::array<std::uint8_t, vlp16::kLasers> band_{};
  std::array<std::uint8_t, kElevationBands> lasers_in_band_{};
  /// Spare bin of intensity_histogram_: firings outside the reference ranges.
  static constexpr std::size_t kNotReference = 256;

  std::uint32_t groups_ = 0;
  std::array<std::uint32_t, vlp16::kLasers> empty_per_laser_{};
  /// Bin 0 also counts the firings without a return (distance 0).
  std::array<std::uint32_t, kRangeBins> range_histogram_{};
  std::array<std::uint32_t, kNotReference + 1U> intensity_histogram_{};
};

}  // namespace lidarwx
