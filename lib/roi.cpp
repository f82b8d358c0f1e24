#include "lidarwx/roi.hpp"

#include <cmath>

#include "lidarwx/trig_table.hpp"

namespace lidarwx {
namespace {

constexpr std::int32_t kMaxBoundMm = 200000;

struct Direction {
  double x;
  double y;
};

// REP-103 direction of a Velodyne azimuth (clockwise from +x): (cos a, -sin a).
Direction direction_of(std::uint32_t azimuth_cdeg) {
  const SinCos sc = sin_cos_cdeg(azimuth_cdeg % kFullTurnCdeg);
  return {static_cast<double>(sc.cos_q30) / kTrigOne, -static_cast<double>(sc.sin_q30) / kTrigOne};
}

// Slab method: where a unit ray from the origin leaves the box footprint; 0 if it misses.
double exit_range_mm(const RoiBox& box, Direction d) {
  double t_low = 0.0;
  double t_high = 1e12;
  const double lows[2] = {static_cast<double>(box.x_min_mm), static_cast<double>(box.y_min_mm)};
  const double highs[2] = {static_cast<double>(box.x_max_mm), static_cast<double>(box.y_max_mm)};
  const double comps[2] = {d.x, d.y};
  for (int axis = 0; axis < 2; ++axis) {
    const double c = comps[axis];
    if (std::fabs(c) < 1e-12) {
      if (lows[axis] > 0.0 || highs[axis] < 0.0) {
        return 0.0;
      }
      continue;
    }
    double t1 = lows[axis] / c;
    double t2 = highs[axis] / c;
    if (t1 > t2) {
      const double swap = t1;
      t1 = t2;
      t2 = swap;
    }
    t_low = t1 > t_low ? t1 : t_low;
    t_high = t2 < t_high ? t2 : t_high;
  }
  return t_high >= t_low ? t_high : 0.0;
}

double cross(Direction a, Direction b) { return a.x * b.y - a.y * b.x; }
double dot(Direction a, Direction b) { return a.x * b.x + a.y * b.y; }

}  // namespace

bool same_roi(const RoiBox& a, const RoiBox& b) {
  return a.x_min_mm == b.x_min_mm && a.x_max_mm == b.x_max_mm && a.y_min_mm == b.y_min_mm &&
         a.y_max_mm == b.y_max_mm && a.z_min_mm == b.z_min_mm && a.z_max_mm == b.z_max_mm &&
         a.min_range_mm == b.min_range_mm;
}

Status validate(const RoiBox& box) {
  const std::int32_t bounds[6] = {box.x_min_mm, box.x_max_mm, box.y_min_mm,
                                  box.y_max_mm, box.z_min_mm, box.z_max_mm};
  for (const std::int32_t b : bounds) {
    if (b < -kMaxBoundMm || b > kMaxBoundMm) {
      return Status::invalid_argument;
    }
  }
  if (box.x_min_mm > box.x_max_mm || box.y_min_mm > box.y_max_mm || box.z_min_mm > box.z_max_mm ||
      box.min_range_mm > static_cast<std::uint32_t>(kMaxBoundMm)) {
    return Status::invalid_argument;
  }
  return Status::ok;
}

RoiMoments RoiAccumulator::moments(DualCounting counting) const {
  // Group 0: echo 1 only, 1: echo 2 only, 2: both (an identical dual pair).
  const Sums& s = sums_;
  const bool paper = counting == DualCounting::paper;
  const std::int64_t w = paper ? 2 : 1;
  const auto uw = static_cast<std::uint64_t>(w);
  // A frame holds fewer than 2^19 samples (the RoiMoments bound), so counts fit 32 bits.
  RoiMoments m;
  m.count[0] = static_cast<std::uint32_t>(s.n[0] + s.n[2]);
  m.count[1] = static_cast<std::uint32_t>(s.n[1] + (paper ? s.n[2] : 0U));
  m.count[2] = 0;
  m.sum_range_mm[0] = s.sum_range_mm[0] + s.sum_range_mm[2];
  m.sum_range_mm[1] = s.sum_range_mm[1] + (paper ? s.sum_range_mm[2] : 0U);
  m.sum_range_mm[2] = 0;
  const auto signed_sum = [w](const PerGroup<std::int64_t>& v) { return v[0] + v[1] + w * v[2]; };
  const auto unsigned_sum = [uw](const PerGroup<std::uint64_t>& v) {
    return v[0] + v[1] + uw * v[2];
  };
  // Sum of the REP-103 azimuths: 36000 per return at or past 18000, minus every azimuth.
  m.sum_phi_cdeg = 36000 * static_cast<std::int64_t>(unsigned_sum(s.n_behind)) -
                   static_cast<std::int64_t>(unsigned_sum(s.sum_azimuth_cdeg));
  m.sum_theta_cdeg = signed_sum(s.sum_theta_cdeg);
  m.sum_intensity = unsigned_sum(s.sum_intensity);
  m.sum_intensity_sq = unsigned_sum(s.sum_intensity_sq);
  m.sum_x = signed_sum(s.sum_x);
  m.sum_y = signed_sum(s.sum_y);
  m.sum_z = signed_sum(s.sum_z);
  m.sum_xx = signed_sum(s.sum_xx);
  m.sum_yy = signed_sum(s.sum_yy);
  m.sum_zz = signed_sum(s.sum_zz);
  m.sum_xy = signed_sum(s.sum_xy);
  m.sum_xz = signed_sum(s.sum_xz);
  m.sum_yz = signed_sum(s.sum_yz);
  return m;
}

void RoiPrefilter::configure(const RoiBox& box, const LaserGeometry& geometry) {
  const Direction corners[4] = {
      {static_cast<double>(box.x_min_mm), static_cast<double>(box.y_min_mm)},
      {static_cast<double>(box.x_min_mm), static_cast<double>(box.y_max_mm)},
      {static_cast<double>(box.x_max_mm), static_cast<double>(box.y_min_mm)},
      {static_cast<double>(box.x_max_mm), static_cast<double>(box.y_max_mm)},
  };
  const double widen = static_cast<double>(geometry.inverse_min_cos_q30) / kTrigOne;
  for (std::uint32_t bin = 0; bin < kBins; ++bin) {
    const std::uint32_t start = bin * kBinCdeg;
    const Direction u0 = direction_of(start);
    const Direction u1 = direction_of(start + kBinCdeg + kMaxSpreadCdeg);
    double best = exit_range_mm(box, u0);
    const double end_range = exit_range_mm(box, u1);
    best = end_range > best ? end_range : best;
    // Between the window ends the exit range is the minimum of convex functions of the
    // angle, so its maximum is at an end or where the active face changes: a corner.
    for (const Direction& c : corners) {
      const double length = std::sqrt(c.x * c.x + c.y * c.y);
      if (length < 1.0) {
        continue;
      }
      const Direction unit{c.x / length, c.y / length};
      // The window sweeps clockwise (Velodyne azimuth grows) from u0 to u1.
      if (cross(u0, unit) <= 0.0 && cross(unit, u1) <= 0.0 && dot(u0, unit) > 0.0) {
        const double r = exit_range_mm(box, unit);
        best = r > best ? r : best;
      }
    }
    // Beam range = horizontal range / cos(elevation); +0.1 % and 8 mm cover rounding.
    const double raw = (best * widen * 1.001 + 8.0) / 2.0;
    max_raw_[bin] = raw >= 65535.0 ? std::uint16_t{65535} : static_cast<std::uint16_t>(raw + 1.0);
  }
}

}  // namespace lidarwx
