// Region of interest: an axis-aligned box in the sensor frame (REP-103), plus a minimum
// beam range. Default: the paper's ego-lane near range, 0 <= x <= 20 m, |y| <= 1.5 m,
// any height (docs/features.md explains why points behind the sensor are excluded).
#pragma once

#include <array>
#include <cstdint>

#include "lidarwx/point.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/status.hpp"

namespace lidarwx {

struct RoiBox {
  std::int32_t x_min_mm = 0;
  std::int32_t x_max_mm = 20000;
  std::int32_t y_min_mm = -1500;
  std::int32_t y_max_mm = 1500;
  std::int32_t z_min_mm = -200000;
  std::int32_t z_max_mm = 200000;
  std::uint32_t min_range_mm = 0;  ///< returns closer than this along the beam are outside

  /// Inclusive on every face. Time: O(1), one unsigned comparison per axis (a value
  /// below the minimum wraps to a large unsigned difference).
  bool contains(const Point& p) const {
    return within(p.x_mm, x_min_mm, x_max_mm) && within(p.y_mm, y_min_mm, y_max_mm) &&
           within(p.z_mm, z_min_mm, z_max_mm) && p.distance_mm >= min_range_mm;
  }

 private:
  static bool within(std::int32_t v, std::int32_t lo, std::int32_t hi) {
    return static_cast<std::uint32_t>(v) - static_cast<std::uint32_t>(lo) <=
           static_cast<std::uint32_t>(hi) - static_cast<std::uint32_t>(lo);
  }
};

/// Every face and the minimum range equal.
bool same_roi(const RoiBox& a, const RoiBox& b);

/// invalid_argument when a min exceeds its max or a bound lies beyond +-200 m.
Status validate(const RoiBox& box);

/// A cheap, conservative pre-test: per 1-degree azimuth bin, the largest raw distance
/// (2 mm units) a return may have and still lie inside the box's x/y footprint. A record
/// beyond it is certainly outside, so most records cost one comparison. The bound is exact
/// over each bin's window (maximum of the ray's exit range at the window ends and at the
/// box corners inside it; docs/features.md), widened for the steepest laser and rounding.
///
/// Memory: 720 bytes. configure(): O(360), init only, uses double arithmetic.
class RoiPrefilter {
 public:
  static constexpr std::uint32_t kBinCdeg = 100;
  static constexpr std::uint32_t kBins = 360;
  /// Returns of a group lie at most this far (cdeg) past the group's azimuth.
  static constexpr std::uint32_t kMaxSpreadCdeg = 300;

  void configure(const RoiBox& box, const LaserGeometry& geometry);

  /// Largest raw distance worth a full test for a group starting at this azimuth.
  std::uint16_t max_distance_raw(std::uint16_t azimuth_cdeg) const {
    return max_raw_[azimuth_cdeg / kBinCdeg];
  }

 private:
  std::array<std::uint16_t, kBins> max_raw_{};
};

/// Integer moments of the ROI returns of one frame; the paper's 16 features derive from them.
///
/// Overflow bound (checked by static_asserts in sensor_pipeline.cpp and by a worst-case test,
/// tests/device/test_accumulator_bounds.cpp):
/// a frame holds at most kMaxPacketsPerFrameLimit = 1024 packets of 384 records, and each
/// record is at most one sample (an identical dual pair is two records, two samples), so
/// n < 2^19. |coordinate| <= 131070 mm + 12 mm < 2^17.001, so every sum of squares or
/// products stays below 2^19 * 2^34.002 < 2^53.01, far from 2^63.
struct RoiMoments {
  std::array<std::uint32_t, 3> count{};         ///< N1, N2, N3
  std::array<std::uint64_t, 3> sum_range_mm{};  ///< per echo
  std::int64_t sum_phi_cdeg = 0;                ///< REP-103 azimuth, (-18000, 18000]
  std::int64_t sum_theta_cdeg = 0;              ///< elevation
  std::uint64_t sum_intensity = 0;
  std::uint64_t sum_intensity_sq = 0;
  std::int64_t sum_x = 0, sum_y = 0, sum_z = 0;
  std::int64_t sum_xx = 0, sum_yy = 0, sum_zz = 0;
  std::int64_t sum_xy = 0, sum_xz = 0, sum_yz = 0;

  /// Number of samples in the "all points" set: N1 + N2 + N3.
  std::uint64_t samples() const {
    return std::uint64_t{count[0]} + std::uint64_t{count[1]} + std::uint64_t{count[2]};
  }
};

/// How an identical dual pair (strongest == last) is counted.
enum class DualCounting : std::uint8_t {
  paper = 0,  ///< as the paper: echo 1 and echo 2, so the point weighs twice in every feature
  distinct,   ///< once, as echo 1
};

/// Adds ROI points one at a time and combines them into RoiMoments at frame end.
///
/// Points are summed in three groups by echo membership (echo 1 only, echo 2 only, both:
/// an identical dual pair), so the hot path has neither a branch on the counting mode nor
/// a weight multiply; moments() applies the weights. Each sum is an array over the groups
/// (not a struct per group): the sums of one point then lie 32 bytes apart, so the
/// compiler adds each in place rather than packing pairs into vector registers, which
/// costs more instructions than it saves here. Time: O(1) per point, 6 products and 15
/// additions. Memory: 15 x 4 x 8 bytes.
class RoiAccumulator {
 public:
  void reset() { sums_ = {}; }

  /// Adds a point known to be inside the ROI.
  void add(const Point& p) {
    // echo 1 -> group 0, echo 2 -> group 1, both -> group 2 (EchoBits minus one); group 3
    // would only take an invalid echo value of 0 and is never read.
    add_to(static_cast<std::size_t>((p.echo - 1U) & 3U), p);
  }

  /// add() for a point whose echo bits are known when compiling (the decoder's hot path).
  template <std::uint8_t kEcho>
  void add_echo(const Point& p) {
    static_assert(kEcho == kEcho1 || kEcho == kEcho2 || kEcho == kEchoBoth, "echo bits");
    add_to(kEcho - 1U, p);
  }

  /// The frame's moments with identical pairs counted as `counting` says. Time: O(1).
  RoiMoments moments(DualCounting counting) const;

 private:
  static constexpr std::size_t kGroups = 4;
  template <class T>
  using PerGroup = std::array<T, kGroups>;

  void add_to(std::size_t g, const Point& p) {
    const std::int64_t x = p.x_mm;
    const std::int64_t y = p.y_mm;
    const std::int64_t z = p.z_mm;
    const std::uint64_t i = p.intensity;
    Sums& s = sums_;
    s.n[g] += 1U;
    s.sum_range_mm[g] += p.distance_mm;
    // REP-103 azimuth in (-18000, 18000]: -a below 18000, 36000 - a from there on, so
    // moments() forms it from the sum of the azimuths and the count of the latter.
    s.sum_azimuth_cdeg[g] += p.azimuth_cdeg;
    s.n_behind[g] += p.azimuth_cdeg >= 18000U ? 1U : 0U;
    s.sum_theta_cdeg[g] += p.elevation_cdeg;
    s.sum_intensity[g] += i;
    s.sum_intensity_sq[g] += i * i;
    s.sum_x[g] += x;
    s.sum_y[g] += y;
    s.sum_z[g] += z;
    s.sum_xx[g] += x * x;
    s.sum_yy[g] += y * y;
    s.sum_zz[g] += z * z;
    s.sum_xy[g] += x * y;
    s.sum_xz[g] += x * z;
    s.sum_yz[g] += y * z;
  }

  struct Sums {
    PerGroup<std::uint64_t> n{};
    PerGroup<std::uint64_t> sum_range_mm{};
    PerGroup<std::uint64_t> sum_azimuth_cdeg{};  ///< Velodyne azimuth
    PerGroup<std::uint64_t> n_behind{};          ///< of them at 18000 and above
    PerGroup<std::int64_t> sum_theta_cdeg{};
    PerGroup<std::uint64_t> sum_intensity{};
    PerGroup<std::uint64_t> sum_intensity_sq{};
    PerGroup<std::int64_t> sum_x{}, sum_y{}, sum_z{};
    PerGroup<std::int64_t> sum_xx{}, sum_yy{}, sum_zz{};
    PerGroup<std::int64_t> sum_xy{}, sum_xz{}, sum_yz{};
  };
  Sums sums_{};
};

}  // namespace lidarwx
