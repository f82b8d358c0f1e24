#include "lidarwx/revolution_returns.hpp"

namespace lidarwx {
namespace {

// Smallest bin whose cumulative count reaches `rank` (1-based); bins.size() - 1 if none.
// bin0_excess is subtracted from bin 0 (taken in place, not from a copy: the copy was
// half of the deepest stack frame on the device).
template <std::size_t N>
std::uint16_t bin_of_rank(const std::array<std::uint32_t, N>& bins, std::uint32_t bin0_excess,
                          std::uint64_t rank) {
  std::uint64_t cumulative = 0;
  for (std::size_t b = 0; b < N; ++b) {
    cumulative += b == 0U ? bins[0] - bin0_excess : bins[b];
    if (cumulative >= rank) {
      return static_cast<std::uint16_t>(b);
    }
  }
  return static_cast<std::uint16_t>(N - 1U);
}

// Nearest rank of the p-th percentile of n values: ceil(p n / 100), at least 1.
std::uint64_t nearest_rank(std::uint64_t n, std::uint64_t percent) {
  const std::uint64_t rank = (n * percent + 99U) / 100U;
  return rank == 0U ? 1U : rank;
}

}  // namespace

void RevolutionReturns::configure(const LaserGeometry& geometry) {
  lasers_in_band_ = {};
  for (std::size_t k = 0; k < vlp16::kLasers; ++k) {
    std::uint8_t band = 0;
    for (const std::int16_t edge : kElevationBandEdgeCdeg) {
      band = static_cast<std::uint8_t>(band + (geometry.elevation_cdeg[k] >= edge ? 1U : 0U));
    }
    band_[k] = band;
    lasers_in_band_[band] = static_cast<std::uint8_t>(lasers_in_band_[band] + 1U);
  }
  reset();
}

void RevolutionReturns::reset() {
  groups_ = 0;
  empty_per_laser_ = {};
  range_histogram_ = {};
  intensity_histogram_ = {};
}

RevolutionSummary RevolutionReturns::summary() const {
  RevolutionSummary out{};
  // Every group fires each laser once per firing sequence, two sequences per group.
  const std::uint32_t firings_per_laser = groups_ * 2U;
  for (std::size_t b = 0; b < kElevationBands; ++b) {
    out.firings[b] = firings_per_laser * lasers_in_band_[b];
  }
  std::uint32_t empty = 0;
  for (std::size_t k = 0; k < vlp16::kLasers; ++k) {
    out.empty[band_[k]] += empty_per_laser_[k];
    empty += empty_per_laser_[k];
  }
  // add_firing() put the empty firings in bin 0: take them out.
  const auto& ranges = range_histogram_;
  for (std::size_t b = 0; b < kRangeBins; ++b) {
    const std::uint32_t returns = b == 0U ? ranges[0] - empty : ranges[b];
    out.returns += returns;
    out.far[0] += b >= kFarBinsM[0] ? returns : 0U;
    out.far[1] += b >= kFarBinsM[1] ? returns : 0U;
  }
  if (out.returns > 0U) {
    out.range_p50_bin = bin_of_rank(ranges, empty, nearest_rank(out.returns, 50));
    out.range_p90_bin = bin_of_rank(ranges, empty, nearest_rank(out.returns, 90));
  }
  for (std::size_t v = 0; v < kNotReference; ++v) {
    out.reference_returns += intensity_histogram_[v];
  }
  if (out.reference_returns > 0U) {
    // The median's byte: the first whose cumulative count reaches half of them.
    std::uint32_t below = 0;
    for (std::size_t v = 0; v < kNotReference; ++v) {
      const std::uint32_t at = intensity_histogram_[v];
      if (at > 0U && 2U * std::uint64_t{below + at} >= out.reference_returns) {
        out.reference_median_byte = static_cast<std::uint32_t>(v);
        out.reference_below = below;
        out.reference_at = at;
        break;
      }
      below += at;
    }
  }
  return out;
}

}  // namespace lidarwx
